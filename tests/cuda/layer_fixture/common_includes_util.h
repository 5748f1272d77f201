// Not compiled: the input of cuda/layer_check_refuses_colmap_ext_include. cuda/ links nothing of
// ours but salientgs_base: a cuda/common file that includes colmap_ext's file utilities is
// refused.
#pragma once

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/file.h"
