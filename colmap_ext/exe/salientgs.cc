// `colmap salientgs`: not built yet (issue 7).
#include <iostream>

#include "colmap_ext/exe/commands.h"

namespace salientgs {

int RunSalientGs(int argc, char** argv) {
  std::cerr << "colmap salientgs: this command is registered but not built yet (issue 7)." << std::endl;
  return 2;
}

}  // namespace salientgs
