// Copyright poseinit authors. A cartoon blob whose legs are lobes of its
// body (after Greenman), as five axis-aligned boxes that overlap: shared by
// the pipeline test (LabelMesh) and the command-line test (an OBJ), which
// must label the same shape. Header-only, no library.
#pragma once

namespace poseinit {
namespace testing_blob {

/// Each box as {x0, y0, z0, x1, y1, z1}, +Y up, metres: a body 1.2 wide, a
/// head above it, arms straight out at mid-height, and under the body two
/// lobes 0.3 high with a notch 0.15 high between them (the +x one is the
/// subject's left when it faces +z). --repair makes them one closed surface.
constexpr double kLobedBlobBoxes[5][6] = {{-0.6, 0.15, -0.4, 0.6, 1.3, 0.4},
                                          {-0.5, 1.3, -0.35, 0.5, 2.0, 0.35},
                                          {-1.3, 0.6, -0.15, 1.3, 0.85, 0.15},
                                          {0.12, 0.0, -0.35, 0.6, 0.3, 0.35},
                                          {-0.6, 0.0, -0.35, -0.12, 0.3, 0.35}};

}  // namespace testing_blob
}  // namespace poseinit
