// Copyright poseinit authors. The files 'poseinit label' writes: labels.json,
// the labelled skeleton PLY, overlays and a contact sheet; and the summary
// 'poseinit inspect' prints.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "poseinit/pipeline/label.h"
#include "poseinit/visualhull/camera.h"
#include "poseinit/visualhull/silhouette.h"
#include "poseinit/visualhull/silhouette_set.h"

namespace poseinit {

/// labels.json. Its top is fixed (schema_version 1): "schema_version",
/// "labels" {name: {found, position [x, y, z] or null, data_vertex or
/// null}}, "confidence", "alignment" (the certificate, as AlignmentToJson),
/// "data_tree" (as DataTreeJson: tree JSON with radii and polylines),
/// "subject", "timings_ms" (stage: milliseconds, in order, and "total");
/// below them "source" (for a silhouette set read from files, with
/// "silhouettes": cameras, views, pairing, threshold, per view its camera,
/// mask and threshold), "skipped_views" (always; [] when none: index,
/// name, image, reason of each view left out), "candidates", "pattern",
/// "options" (with "silhouettes", the read options, for a set read from
/// files). Positions are
/// in the input's frame and units; a label's is its data vertex's, but for
/// a head moved off a loop cut (PartLabel::position). `indent` < 0: one
/// line. (WriteLabelOutputs adds "outputs", the files written beside it.)
std::string LabelsJson(const LabelResult& result, int indent = 2);

/// The skeleton as an ASCII PLY (element vertex: x y z red green blue;
/// element edge: vertex1 vertex2): every skeleton point grey, the data
/// tree's vertices dark blue, and the skeleton point nearest each label's
/// position in its label's colour (LabelColour). Throws std::invalid_argument naming `path` when it
/// cannot be written.
void WriteLabelledSkeletonPly(const std::string& path, const LabelResult& result);

/// One view for the pictures: a camera and its background (the photo or
/// the silhouette), of the camera's size.
struct OverlayView {
  Camera camera;
  /// The silhouette; used when `image_path` is empty or unreadable as a
  /// colour image.
  Mask silhouette;
  /// An image to draw on instead of the silhouette (e.g. the photo);
  /// optional.
  std::string image_path;
  /// The view's number in the file name (overlay_NN.png) and caption; < 0:
  /// its position in the list of views.
  int index = -1;
};

/// Writes overlay_NN.png (NN = the view's index, two digits) for every view and
/// contact_sheet.png into `dir`; returns the paths written. Throws
/// std::invalid_argument naming a file that cannot be written.
std::vector<std::string> WriteOverlays(const std::string& dir, const LabelResult& result,
                                       const std::vector<OverlayView>& views);

/// Writes the outputs of one labelled frame into `dir` (created if needed):
/// labels.json, skeleton.ply, hull.ply (when result has a hull) and, with
/// `overlays`, the overlays and contact sheet of `views` (as
/// WriteOverlays). Adds the time of writing all but labels.json itself as
/// the stage "write" of result->timings_ms. Returns the paths written,
/// labels.json first.
///
/// Atomic as a whole: every file is written to a temporary name in `dir`
/// (TemporaryPathFor), every write checked; then, by renames only, the old
/// labels.json is put aside, the other files are put in place, the files
/// of an earlier result this one does not write (skeleton.ply, hull.ply,
/// overlay_NN.png, contact_sheet.png) are put aside, and labels.json is
/// put in place last; what was put aside is removed after. labels.json records every other file of its
/// result ("outputs": file, bytes, fnv1a64), so a folder that holds a
/// labels.json holds exactly the files it lists; an interruption (kill -9)
/// leaves the old result, the new one, or, killed within the few renames
/// of the commit, no labels.json (no result). Temporaries of a writer
/// that died are removed by the next write into `dir`. Throws
/// std::invalid_argument naming DIR/NAME ("cannot write: No space left on
/// device"); the old result is then untouched.
std::vector<std::string> WriteLabelOutputs(const std::string& dir, LabelResult* result,
                                           const std::vector<OverlayView>& views,
                                           bool overlays);

/// The lock file of an output folder (OutputFolderLock).
inline constexpr const char* kOutputLockName = ".poseinit.lock";

/// An exclusive lock of an output folder while the object lives, so that
/// two runs never write one folder at once: flock(2) on
/// DIR/.poseinit.lock (the folder is created if needed), which holds the
/// holder's pid. The lock dies with its process (kill -9 leaves no stale
/// lock); the file is removed when the object is destroyed. Throws
/// std::invalid_argument "DIR: another poseinit is writing here (pid N)"
/// when another process holds it.
/// A folder the lock created is removed again when the run leaves it
/// empty (it failed before writing anything).
class OutputFolderLock {
 public:
  explicit OutputFolderLock(const std::string& dir);
  ~OutputFolderLock();
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;

 private:
  std::string dir_;
  std::string path_;
  int fd_ = -1;
  bool created_ = false;
};

/// The temporary name of `path` while it is written: ".STEM.tmp-PID.EXT"
/// in the same folder (skeleton.ply: .skeleton.tmp-PID.ply), hidden, and
/// with the extension the writers go by.
std::string TemporaryPathFor(const std::string& path);

/// Removes the temporaries (TemporaryPathFor) in `dir` of writers whose
/// process is gone (killed before their commit).
void RemoveAbandonedTemporaries(const std::string& dir);

/// One silhouette-set frame as `poseinit label` runs it: ReadSilhouetteSet
/// of `path` with `read` (timed as the stage "read"; its record in
/// LabelResult::silhouettes), LabelSilhouettes, then WriteLabelOutputs into
/// `out_dir` (with the overlays of the views kept when `overlays`).
/// `on_read`, when given, is called with the set as soon as it is read
/// (for the caller to print its warnings before the labelling). Throws as
/// those do.
LabelResult LabelSilhouetteFolder(
    const std::string& path, const std::string& out_dir, const LabelOptions& options,
    bool overlays, const SilhouetteSetReadOptions& read = {},
    const std::function<void(const SilhouetteSet&)>& on_read = nullptr);

/// The views to draw for a silhouette set (its cameras and masks).
std::vector<OverlayView> ViewsOf(const SilhouetteSet& set);

/// A readable summary of a labels.json text (labels, confidence, subject,
/// timings). Throws std::invalid_argument naming `source` when the text is
/// not labels.json (malformed JSON, another schema_version, a missing
/// section).
std::string InspectLabelsJson(const std::string& text, const std::string& source);

}  // namespace poseinit
