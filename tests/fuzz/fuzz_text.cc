// Copyright poseinit authors. libFuzzer target for a reader that parses text
// in memory. POSEINIT_FUZZ_READER selects it (one executable per reader):
//   1 tree JSON (ParseTreeJson), 2 alignment certificate (ParseAlignmentJson),
//   3 pose file (ParsePoseJson), 4 ground truth (ParseGroundTruth).
// A std::exception is a bad input's expected outcome; a crash, a sanitizer
// report, a timeout or a leak is a finding.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_util.h"
#include "poseinit/core/json_io.h"

#if POSEINIT_FUZZ_READER == 3
#include "poseinit/visualhull/synthetic_human.h"
#elif POSEINIT_FUZZ_READER == 4
#include "poseinit/pipeline/score.h"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
#if POSEINIT_FUZZ_READER == 4
  // Joints files look for a mesh beside them: give it a real folder.
  const std::string source = poseinit_fuzz::ScratchDir() + "/fuzz_joints.json";
#else
  const std::string source = "fuzz-input.json";
#endif
  try {
#if POSEINIT_FUZZ_READER == 1
    poseinit::ParseTreeJson(text, source);
#elif POSEINIT_FUZZ_READER == 2
    poseinit::ParseAlignmentJson(text, source);
#elif POSEINIT_FUZZ_READER == 3
    poseinit::ParsePoseJson(text, source);
#elif POSEINIT_FUZZ_READER == 4
    poseinit::ParseGroundTruth(text, source);
#else
#error "POSEINIT_FUZZ_READER must be 1 to 4"
#endif
    poseinit_fuzz::Read();
  } catch (const std::exception& error) {
    poseinit_fuzz::CheckError(error, source);
  }
  return 0;
}
