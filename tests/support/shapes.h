// The procedural meshes of the tests: the stability suite's (svolod/tools/shapes.h).
#pragma once

#include "svolod/tools/shapes.h"

namespace svolod::test_support {

using tools::Append;
using tools::BakeTriangleMesh;
using tools::Box;
using tools::Square;
using tools::UvSphere;
using tools::WriteGreyImage;

}  // namespace svolod::test_support
