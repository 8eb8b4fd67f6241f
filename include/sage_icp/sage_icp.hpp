// Umbrella header: the pipeline, its policies (plain and semantic), RDI, KISS-ICP and the presets.
#pragma once

#include "sage_icp/dynamic_instance_removal.hpp"
#include "sage_icp/kiss_icp.hpp"
#include "sage_icp/pipeline.hpp"
#include "sage_icp/presets.hpp"
