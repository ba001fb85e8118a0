#pragma once
// The files of a run folder (docs/formats.md), named in one place: what `simulate`, `evaluate`,
// `evaluate-kitti`, `render` and the Python module write and read.
//
//   run.json                   what the run was, its status ("running", "complete", "failed")
//   scans/NNNNNN.pcd           the points (simulate; evaluate --keep-scans)
//   labels/NNNNNN.json         the frame's ground truth; written last: it marks a frame complete
//   kitti/velodyne/NNNNNN.bin  the points as KITTI velodyne files (simulate --format kitti)
//   net/                       the SUMO network netconvert built
//   records/NNNNNN.json        evaluate: one frame's estimates and their scores
//   records/manifest.json      evaluate: what the records depend on (--resume checks it)
//   summary.json, objects.csv, report.md, plots/, comparison.json, worst/   evaluate's results

#include <filesystem>
#include <string>
#include <vector>

namespace velopose::testbed {

// The file stem of frame k: 000012.
std::string FrameName(int k);

class RunLayout {
 public:
  explicit RunLayout(std::filesystem::path dir) : dir_(std::move(dir)) {}
  const std::filesystem::path& dir() const { return dir_; }

  std::filesystem::path run_json() const { return dir_ / "run.json"; }
  std::filesystem::path scans_dir() const { return dir_ / "scans"; }
  std::filesystem::path scan(int k) const { return scans_dir() / (FrameName(k) + ".pcd"); }
  std::filesystem::path labels_dir() const { return dir_ / "labels"; }
  std::filesystem::path labels(int k) const { return labels_dir() / (FrameName(k) + ".json"); }
  std::filesystem::path kitti_dir() const { return dir_ / "kitti"; }
  std::filesystem::path kitti_velodyne_dir() const { return kitti_dir() / "velodyne"; }
  std::filesystem::path kitti_scan(int k) const { return kitti_velodyne_dir() / (FrameName(k) + ".bin"); }
  // A run made from KITTI-like files: velodyne/NNNNNN.pcd beside labels/ (render reads it).
  std::filesystem::path velodyne_pcd(int k) const { return dir_ / "velodyne" / (FrameName(k) + ".pcd"); }
  std::filesystem::path net_dir() const { return dir_ / "net"; }
  std::filesystem::path records_dir() const { return dir_ / "records"; }
  std::filesystem::path records(int k) const { return records_dir() / (FrameName(k) + ".json"); }
  std::filesystem::path manifest() const { return records_dir() / "manifest.json"; }
  std::filesystem::path summary() const { return dir_ / "summary.json"; }
  std::filesystem::path objects_csv() const { return dir_ / "objects.csv"; }
  std::filesystem::path report() const { return dir_ / "report.md"; }
  std::filesystem::path plots_dir() const { return dir_ / "plots"; }
  std::filesystem::path comparison() const { return dir_ / "comparison.json"; }
  std::filesystem::path worst_dir() const { return dir_ / "worst"; }

  // How many leading frames have their labels file (complete frames of a simulate run).
  int CompleteFrames(int frames) const;
  // How many leading frames have their records file (complete frames of an evaluate run).
  int CompleteRecords(int frames) const;

  // The entries each command owns in its folder (OutputFolder::entries).
  static std::vector<std::string> SimulateEntries();
  static std::vector<std::string> EvaluateEntries();
  static std::vector<std::string> EvaluateKittiEntries();

 private:
  std::filesystem::path dir_;
};

}  // namespace velopose::testbed
