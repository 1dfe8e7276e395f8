// Copyright poseinit authors. libFuzzer target for a reader that takes a
// path: the input is written to a file named POSEINIT_FUZZ_FILE (its
// extension picks the format) in a scratch folder, then read with
// POSEINIT_FUZZ_READER: 1 ReadCameraSet, 2 ReadMesh.
// A std::exception is a bad input's expected outcome; a crash, a sanitizer
// report, a timeout or a leak is a finding.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_util.h"

#if POSEINIT_FUZZ_READER == 1
#include "poseinit/visualhull/camera_io.h"
#elif POSEINIT_FUZZ_READER == 2
#include "poseinit/visualhull/mesh_io.h"
#else
#error "POSEINIT_FUZZ_READER must be 1 or 2"
#endif

#if POSEINIT_FUZZ_READER == 1
// Middlebury files take their image sizes from the images beside them: the
// seeds name v0.png .. v3.png, each the 33 bytes that open a 640x480 PNG
// (signature and IHDR, all the reader looks at).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const uint8_t png[33] = {0x89, 'P',  'N',  'G',  '\r', '\n', 0x1a, '\n', 0,    0, 0,
                           13,   'I',  'H',  'D',  'R',  0,    0,    0x02, 0x80, 0, 0,
                           0x01, 0xe0, 8,    0,    0,    0,    0,    0,    0,    0, 0};
  for (int i = 0; i < 4; ++i) {
    poseinit_fuzz::WriteFile("v" + std::to_string(i) + ".png", png, sizeof(png));
  }
  return 0;
}
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = poseinit_fuzz::WriteFile(POSEINIT_FUZZ_FILE, data, size);
  try {
#if POSEINIT_FUZZ_READER == 1
    poseinit::ReadCameraSet(path);
#else
    poseinit::ReadMesh(path);
#endif
    poseinit_fuzz::Read();
  } catch (const std::exception& error) {
    poseinit_fuzz::CheckError(error, path);
  }
  return 0;
}
