// Copyright poseinit authors. libFuzzer target for a reader that takes a
// path: the input is written to a file named POSEINIT_FUZZ_FILE (its
// extension picks the format) in a scratch folder, then read with
// POSEINIT_FUZZ_READER: 1 ReadCameraSet, 2 ReadMesh.
// A reader of two files (a COLMAP model: cameras + images in a folder) is
// given POSEINIT_FUZZ_SECOND_FILE too: the input is cut at the first
// kSeparator, the bytes before it are POSEINIT_FUZZ_FILE, those after it
// POSEINIT_FUZZ_SECOND_FILE (empty without a separator), and the folder
// POSEINIT_FUZZ_PATH is read. With POSEINIT_FUZZ_UNKNOWN_SIZE, cameras are
// read with CameraReadOptions::allow_unknown_size.
// A std::exception is a bad input's expected outcome; a crash, a sanitizer
// report, a timeout or a leak is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>

#include "fuzz_util.h"

#if POSEINIT_FUZZ_READER == 1
#include "poseinit/visualhull/camera_io.h"
#elif POSEINIT_FUZZ_READER == 2
#include "poseinit/visualhull/mesh_io.h"
#else
#error "POSEINIT_FUZZ_READER must be 1 or 2"
#endif

#if POSEINIT_FUZZ_READER == 1
// Middlebury files and projection lists take their image sizes from the
// images beside them: the seeds name v0.png .. v3.png and cam00 .. cam02
// (cam00.png ...), each the 33 bytes that open a 640x480 PNG (signature and
// IHDR, all the reader looks at). A COLMAP model's folder is `model`.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const uint8_t png[33] = {0x89, 'P',  'N',  'G',  '\r', '\n', 0x1a, '\n', 0,    0, 0,
                           13,   'I',  'H',  'D',  'R',  0,    0,    0x02, 0x80, 0, 0,
                           0x01, 0xe0, 8,    0,    0,    0,    0,    0,    0,    0, 0};
  for (int i = 0; i < 4; ++i) {
    poseinit_fuzz::WriteFile("v" + std::to_string(i) + ".png", png, sizeof(png));
  }
  for (int i = 0; i < 3; ++i) {
    poseinit_fuzz::WriteFile("cam0" + std::to_string(i) + ".png", png, sizeof(png));
  }
  std::filesystem::create_directories(poseinit_fuzz::ScratchDir() + "/model");
  return 0;
}
#endif

#ifdef POSEINIT_FUZZ_SECOND_FILE
// Between the two files of a two-file input (the seeds hold it; the
// dictionary too, so that mutations can put it back).
constexpr std::string_view kSeparator = "\n#poseinit-fuzz: next file#\n";
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
#ifdef POSEINIT_FUZZ_SECOND_FILE
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const size_t cut = std::min(input.find(kSeparator), size);
  const size_t rest = std::min(cut + kSeparator.size(), size);
  poseinit_fuzz::WriteFile(POSEINIT_FUZZ_FILE, data, cut);
  poseinit_fuzz::WriteFile(POSEINIT_FUZZ_SECOND_FILE, data + rest, size - rest);
  const std::string path = poseinit_fuzz::ScratchDir() + "/" + POSEINIT_FUZZ_PATH;
#else
  const std::string path = poseinit_fuzz::WriteFile(POSEINIT_FUZZ_FILE, data, size);
#endif
  try {
#if POSEINIT_FUZZ_READER == 1 && defined(POSEINIT_FUZZ_UNKNOWN_SIZE)
    // As label and hull read cameras (ReadSilhouetteSet): a camera whose size
    // is in neither the file nor an image beside it is left unsized.
    poseinit::CameraReadOptions options;
    options.allow_unknown_size = true;
    poseinit::ReadCameraSet(path, options);
#elif POSEINIT_FUZZ_READER == 1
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
