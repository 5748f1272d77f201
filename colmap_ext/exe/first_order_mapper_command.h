// `colmap first_order_mapper` as a typed call: everything the command takes, as
// one struct, and the entry point that both its main (first_order_mapper.cc, once
// argv is parsed) and the salientgs pipeline (pipeline_stages.cc) run in-process.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/global_sfm/first_order_mapper.h"

namespace salientgs {

struct FirstOrderMapperCommandOptions {
  std::string database_path;  // --database_path: verified two-view geometries
  std::string image_path;     // --image_path: point colours; empty: none
  std::string output_path;    // --output_path: models go to output_path/0, /1, ...
  FirstOrderMapperOptions mapper;  // --FirstOrderMapper.*
};

// Parses the command's --FirstOrderMapper.* options (no paths), as salientgs forwards
// them, into `options` and checks them as the command does; errors are printed naming
// the option, and `options` is left as it was.
bool ParseFirstOrderMapperSectionOptions(const std::vector<std::string>& section_args,
                                         FirstOrderMapperCommandOptions* options);

// The command after its parse: checks `options`, maps, writes the models, suspect.txt
// and output_path/first_order_mapper.ini (every option it ran with), and prints the
// summary. Errors are printed ("first_order_mapper: ..."); returns the command's exit code.
int RunFirstOrderMapperCommand(const FirstOrderMapperCommandOptions& options);

}  // namespace salientgs
