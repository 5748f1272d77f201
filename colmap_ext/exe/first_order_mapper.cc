// `colmap first_order_mapper`: not built yet (issue 4).
#include <iostream>

#include "colmap_ext/exe/commands.h"

namespace salientgs {

int RunFirstOrderMapper(int argc, char** argv) {
  std::cerr << "colmap first_order_mapper: this command is registered but not built yet (issue 4)." << std::endl;
  return 2;
}

}  // namespace salientgs
