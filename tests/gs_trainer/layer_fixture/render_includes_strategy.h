// Not compiled: the input of gs_trainer/layer_check_refuses_wrong_way_include, a render
// file that includes a header of the strategy layer above it.
#pragma once

#include "gs_trainer/render/backend.h"
#include "gs_trainer/strategy/mcmc_strategy.h"
