// All observation models.
#pragma once

#include "hmcl/observation/attitude_model.hpp"
#include "hmcl/observation/beams.hpp"
#include "hmcl/observation/endpoint_model.hpp"
#include "hmcl/observation/height_model.hpp"
#include "hmcl/observation/range_model.hpp"
#include "hmcl/observation/raycast_model.hpp"
