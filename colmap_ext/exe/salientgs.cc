// `colmap salientgs`: the whole pipeline in one command, as
// `automatic_reconstructor` is for COLMAP's own commands:
//   feature_extractor (COLMAP) -> fv_mst_matcher -> first_order_mapper -> gs_train
// Each stage's options are accepted as --Section.option: COLMAP's are forwarded
// to it, ours are parsed once into the stage's typed options, which the pipeline
// hands to the command's typed entry point (in-process, no argv). All of them are
// saved to <workspace>/project.ini. A stage whose outputs exist and whose inputs
// and options are unchanged is skipped.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>

#include "colmap_ext/controllers/colmap_runner.h"
#include "colmap_ext/controllers/option_manager.h"
#include "colmap_ext/exe/commands.h"
#include "colmap_ext/exe/first_order_mapper_command.h"
#include "colmap_ext/exe/fv_mst_matcher_command.h"
#include "colmap_ext/exe/gs_train_command.h"
#include "colmap_ext/exe/pipeline_stages.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/subprocess.h"
#include "colmap_ext/util/timer.h"
#include "gs_trainer/train/gs_train_options.h"

namespace salientgs {

int RunSalientGs(int argc, char** argv) {
  PipelineOptions options;
  OptionManager manager("salientgs");
  manager.AddRequiredOption("image_path", &options.image_path, "folder of input photos");
  manager.AddRequiredOption("workspace_path", &options.workspace_path,
                            "output folder: database.db, sparse/0, gs/, project.ini, report.html, report_files/");
  manager.AddDefaultOption("overwrite", &options.overwrite, "redo every stage even when its outputs are current");
  manager.AddDefaultOption("single_camera", &options.single_camera,
                           "-1: one camera when all images have the same size; 0/1 force it off/on");
  manager.AddDefaultOption("use_gpu", &options.use_gpu, "GPU SIFT in COLMAP (needs a display in Debian's build)");
  manager.AddDefaultOption("skip_training", &options.skip_training, "stop after the SfM stages");
  options.report.Register(&manager);
  for (const auto& section : PipelineOptions::kForwardedSections) {
    manager.AddPassThroughSection(section, "forwarded to the stage that owns it (see colmap <stage> -h)");
  }
  if (!manager.Parse(argc, argv)) return manager.HelpRequested() ? 0 : 1;
  if (!options.Check()) return 1;
  FindRealColmapExecutable();  // before anything is written: its stages need the real COLMAP
  for (const auto& section : PipelineOptions::kForwardedSections) {
    options.forwarded[section] = manager.PassThroughArgs(section);
  }
  // The report shows held-out views: hold out every 8th image unless told otherwise.
  if (!manager.IsSet("GsTrain.eval")) {
    options.forwarded["GsTrain"].insert(options.forwarded["GsTrain"].end(), {"--GsTrain.eval", "1"});
  }
  // And its held-out PSNR curve: 20 cheap evaluations over the run.
  if (!manager.IsSet("GsTrain.eval_every")) {
    const auto given = manager.PassThroughValues("GsTrain");
    const auto it = given.find("iterations");
    const int iterations = it != given.end() ? std::atoi(it->second.c_str()) : GsTrainOptions().iterations;
    const int every = std::max(1, iterations / 20);
    options.forwarded["GsTrain"].insert(options.forwarded["GsTrain"].end(),
                                        {"--GsTrain.eval_every", std::to_string(every)});
  }
  // Every stage's options, parsed and checked before the first stage starts: a typo in
  // the last stage's section must not wait for the SfM stages to finish.
  CheckColmapOptions("feature_extractor", options.Forwarded({"ImageReader", "SiftExtraction"}));
  if (!ParseFvMstMatcherSectionOptions(options.Forwarded({"FvMstMatching", "SiftMatching"}),
                                       &options.fv_mst_matcher) ||
      !ParseFirstOrderMapperSectionOptions(options.Forwarded({"FirstOrderMapper"}), &options.first_order_mapper) ||
      (!options.skip_training && !ParseGsTrainSectionOptions(options.Forwarded({"GsTrain"}), &options.gs_train))) {
    std::cerr << "ERROR: salientgs: invalid stage options (see above); nothing was run" << std::endl;
    return 1;
  }
  CreateDirIfNotExists(options.workspace_path);
  manager.WriteIni(JoinPaths(options.workspace_path, "project.ini"));
  if (RunPipeline(options)) return 0;
  return InterruptSignal() != 0 ? 128 + InterruptSignal() : 1;  // as a shell reports a signal
}

}  // namespace salientgs
