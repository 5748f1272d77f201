// `colmap synthesize_scene`: not built yet (the synthetic-scene work).
#include <iostream>

#include "colmap_ext/exe/commands.h"

namespace salientgs {

int RunSynthesizeScene(int argc, char** argv) {
  std::cerr << "colmap synthesize_scene: this command is registered but not built yet (the synthetic-scene work)." << std::endl;
  return 2;
}

}  // namespace salientgs
