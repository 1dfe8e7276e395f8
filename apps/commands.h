// Copyright poseinit authors. The subcommands of the poseinit executable.
#pragma once

namespace poseinit {

/// Each subcommand gets argv with argv[0] = "poseinit <command>" and returns
/// the process exit code. Bad input throws; main() prints one line and
/// exits 1. Usage errors print CLI11's message and exit non-zero
/// (--help exits 0).
int RunAlign(int argc, char** argv);
int RunBody(int argc, char** argv);
int RunBench(int argc, char** argv);
int RunCameras(int argc, char** argv);
int RunCamerasCheck(int argc, char** argv);
int RunCamerasConvert(int argc, char** argv);
int RunEvaluate(int argc, char** argv);
int RunHull(int argc, char** argv);
int RunInspect(int argc, char** argv);
int RunLabel(int argc, char** argv);
int RunLabelMesh(int argc, char** argv);
int RunRender(int argc, char** argv);
int RunRig(int argc, char** argv);
int RunSkeleton(int argc, char** argv);
int RunSynth(int argc, char** argv);
int RunTruth(int argc, char** argv);

}  // namespace poseinit
