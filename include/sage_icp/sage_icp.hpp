// Umbrella header: the pipeline, its policies and the KISS-ICP composition.
#pragma once

#include "sage_icp/kiss_icp.hpp"
#include "sage_icp/pipeline.hpp"
