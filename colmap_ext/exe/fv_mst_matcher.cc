// `colmap fv_mst_matcher`: not built yet (issue 3).
#include <iostream>

#include "colmap_ext/exe/commands.h"

namespace salientgs {

int RunFvMstMatcher(int argc, char** argv) {
  std::cerr << "colmap fv_mst_matcher: this command is registered but not built yet (issue 3)." << std::endl;
  return 2;
}

}  // namespace salientgs
