// The pose conversions now live in hmcl/geometry/geometry.hpp; these names stay for the
// localization sources that still spell them hmcl::localization::.
#pragma once

#include "hmcl/geometry/geometry.hpp"

namespace hmcl::localization {

using geometry::rollPitch;
using geometry::toArrays;
using geometry::toIsometry;
using geometry::toPose;

}  // namespace hmcl::localization
