// Drives the built `colmap` front-end as a user would.
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/subprocess.h"
#include "tests/testing/testing.h"

namespace salientgs {
namespace {

struct FrontEndRun {
  int exit_code;
  std::string output;
};

FrontEndRun RunFrontEnd(const std::vector<std::string>& args, const testing::TempDir& dir,
                std::map<std::string, std::string> env = {}) {
  std::vector<std::string> argv = {testing::FrontEndExecutable()};
  argv.insert(argv.end(), args.begin(), args.end());
  SubprocessOptions options;
  options.log_path = dir.File("frontend.log");
  options.env = std::move(env);
  const auto result = RunSubprocess(argv, options);
  return {result.exit_code, ReadTextFile(options.log_path)};
}

TEST(FrontEnd, HelpListsOurCommandsThenColmaps) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  const FrontEndRun run = RunFrontEnd({"help"}, dir);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  for (const char* ours : {"fv_mst_matcher", "first_order_mapper", "gs_train", "salientgs"}) {
    EXPECT_NE(run.output.find(ours), std::string::npos) << ours;
  }
  const size_t ours = run.output.find("first_order_mapper");
  const size_t colmaps = run.output.find("automatic_reconstructor");
  ASSERT_NE(colmaps, std::string::npos) << run.output;
  EXPECT_LT(ours, colmaps);
  EXPECT_NE(run.output.find("point_triangulator"), std::string::npos);
}

TEST(FrontEnd, ForwardsArgvUntouchedAndExitCode) {
  testing::TempDir dir;
  const std::string fake = dir.File("fake_colmap");
  {
    std::ofstream f(fake);
    f << "#!/bin/sh\nfor a in \"$@\"; do echo \"ARG[$a]\"; done\nexit 7\n";
  }
  chmod(fake.c_str(), 0755);
  const FrontEndRun run = RunFrontEnd({"mapper", "--database_path", "a b.db", "--Mapper.num_threads", "2", ""}, dir,
                              {{"SALIENTGS_COLMAP_EXE", fake}});
  EXPECT_EQ(run.exit_code, 7);
  EXPECT_EQ(run.output, "ARG[mapper]\nARG[--database_path]\nARG[a b.db]\nARG[--Mapper.num_threads]\nARG[2]\nARG[]\n");
}

TEST(FrontEnd, ForwardedFailureMatchesRealColmap) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  const std::vector<std::string> args = {"model_analyzer", "--path", dir.File("no_model")};
  const FrontEndRun ours = RunFrontEnd(args, dir);
  std::vector<std::string> real_argv = {testing::RealColmapExecutable()};
  real_argv.insert(real_argv.end(), args.begin(), args.end());
  const auto real = RunSubprocess(real_argv, {dir.File("real.log")});
  EXPECT_EQ(ours.exit_code, real.exit_code);
  EXPECT_NE(ours.output.find("do not exist"), std::string::npos) << ours.output;
}

TEST(FrontEnd, ForwardedCommandWorks) {
  SKIP_WITHOUT_COLMAP();
  testing::TempDir dir;
  const FrontEndRun run = RunFrontEnd({"database_creator", "--database_path", dir.File("db.db")}, dir);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(ExistsFile(dir.File("db.db")));
}

TEST(FrontEnd, MissingRealColmapIsAClearError) {
  testing::TempDir dir;
  const FrontEndRun run = RunFrontEnd({"mapper"}, dir, {{"SALIENTGS_COLMAP_EXE", dir.File("nothing")}});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("SALIENTGS_COLMAP_EXE"), std::string::npos) << run.output;
}

TEST(FrontEnd, ColmapExecutableThatIsOurselvesIsAClearError) {
  // Pointing SALIENTGS_COLMAP_EXE at our own front-end (directly or through a link) used to hand
  // every forwarded command back to ourselves, forever.
  testing::TempDir dir;
  const std::string link = dir.File("colmap");
  ASSERT_EQ(symlink(testing::FrontEndExecutable().c_str(), link.c_str()), 0);
  for (const std::string& exe : {testing::FrontEndExecutable(), link}) {
    const FrontEndRun run = RunFrontEnd({"mapper", "--help"}, dir, {{"SALIENTGS_COLMAP_EXE", exe}});
    EXPECT_EQ(run.exit_code, 1) << exe;
    EXPECT_NE(run.output.find("own `colmap` front-end"), std::string::npos) << run.output;
  }
  // Our pipeline's own COLMAP stages see the same error, before anything is written.
  const std::string images = dir.File("images");
  CreateDirIfNotExists(images);
  std::ofstream(JoinPaths(images, "a.jpg")) << "not decoded before the check";
  const FrontEndRun run = RunFrontEnd({"salientgs", "--image_path", images, "--workspace_path", dir.File("ws")}, dir,
                                      {{"SALIENTGS_COLMAP_EXE", link}});
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("own `colmap` front-end"), std::string::npos) << run.output;
  EXPECT_FALSE(ExistsDir(dir.File("ws")));
}

TEST(FrontEnd, EvaluatePosesWithoutCommonImagesIsAnErrorNotInfinities) {
  testing::TempDir dir;
  const std::string a = dir.File("a"), b = dir.File("b");
  CreateDirIfNotExists(a);
  CreateDirIfNotExists(b);
  auto write_model = [](const std::string& path, const std::string& name) {
    std::ofstream(JoinPaths(path, "cameras.txt")) << "1 PINHOLE 100 100 100 100 50 50\n";
    std::ofstream(JoinPaths(path, "images.txt")) << "1 1 0 0 0 0 0 0 1 " << name << "\n\n";
    std::ofstream(JoinPaths(path, "points3D.txt")) << "";
  };
  write_model(a, "x.jpg");
  write_model(b, "y.jpg");
  const FrontEndRun run = RunFrontEnd({"evaluate_poses", "--model_path", a, "--gt_path", b}, dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("0 image name(s) in common"), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("inf"), std::string::npos) << run.output;
}

TEST(FrontEnd, MatcherChecksForwardedColmapOptionsFirst) {
  SKIP_WITHOUT_COLMAP();
  // The option is refused before the database is even opened (it used to write raw matches first).
  testing::TempDir dir;
  const FrontEndRun run = RunFrontEnd(
      {"fv_mst_matcher", "--database_path", dir.File("not_there.db"), "--SiftMatching.bogus", "1"}, dir);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("--SiftMatching.bogus is not an option of COLMAP's matches_importer"), std::string::npos)
      << run.output;
  EXPECT_FALSE(ExistsFile(dir.File("not_there.db")));
}

TEST(FrontEnd, WrongChoiceIsAnErrorNamingTheOptionAndItsNames) {
  testing::TempDir dir;
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {{"first_order_mapper", "--database_path", dir.File("db.db"), "--output_path", dir.File("sparse"),
             "--FirstOrderMapper.ba_loss", "l1"},
            "--FirstOrderMapper.ba_loss (command line): 'l1' is not one of cauchy | huber | trivial"},
           {{"gs_train", "--image_path", dir.path(), "--input_path", dir.path(), "--output_path", dir.File("out"),
             "--GsTrain.device", "tpu"},
            "--GsTrain.device (command line): 'tpu' is not one of auto | cpu | cuda"},
           {{"fv_mst_matcher", "--database_path", dir.File("db.db"), "--FvMstMatching.descriptor_matcher", "flann"},
            "--FvMstMatching.descriptor_matcher (command line): 'flann' is not one of salientgs | colmap"}}) {
    const FrontEndRun run = RunFrontEnd(c.args, dir);
    EXPECT_EQ(run.exit_code, 1) << c.args[0] << ": " << run.output;
    EXPECT_NE(run.output.find(c.message), std::string::npos) << c.args[0] << ": " << run.output;
  }
  // -h lists the names.
  const FrontEndRun help = RunFrontEnd({"first_order_mapper", "-h"}, dir);
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--FirstOrderMapper.track_conflict_policy arg [split]"), std::string::npos)
      << help.output;
  EXPECT_NE(help.output.find("{split | drop}"), std::string::npos) << help.output;
}

TEST(FrontEnd, OurCommandsAnswerHelp) {
  testing::TempDir dir;
  for (const char* command : {"fv_mst_matcher", "first_order_mapper", "gs_train", "salientgs"}) {
    const FrontEndRun run = RunFrontEnd({command, "-h"}, dir);
    EXPECT_NE(run.output.find(command), std::string::npos) << command << ": " << run.output;
  }
}

}  // namespace
}  // namespace salientgs
