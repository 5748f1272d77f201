// Not compiled: the input of global_sfm/layer_check_refuses_wrong_way_include. A file of the
// rotation-averaging library (one of several in colmap_ext/global_sfm/) that includes a header
// of the bundle-adjustment library, which it does not link: the header map, not the folder,
// says whose header it is.
#pragma once

#include "colmap_ext/global_sfm/geometry.h"
#include "colmap_ext/global_sfm/bundle_adjustment.h"
