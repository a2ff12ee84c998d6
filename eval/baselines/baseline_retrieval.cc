#include "eval/baselines/baseline_retrieval.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "metrics/base/progress.h"

namespace rio10 {

std::vector<float> TinyImageDescriptor(const ColorImage& image) {
  // cv::Mat over the RGB bytes; the grey conversion weights are OpenCV's (RGB order given).
  const cv::Mat rgb(image.height, image.width, CV_8UC3,
                    const_cast<Rgb8*>(image.pixels.data()));  // read-only use
  cv::Mat grey, tiny;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  cv::resize(grey, tiny, cv::Size(kTinyImageWidthPx, kTinyImageHeightPx), 0, 0, cv::INTER_AREA);
  std::vector<float> d(static_cast<std::size_t>(kTinyImageWidthPx * kTinyImageHeightPx));
  for (int r = 0; r < kTinyImageHeightPx; ++r) {
    for (int c = 0; c < kTinyImageWidthPx; ++c) {
      d[static_cast<std::size_t>(r * kTinyImageWidthPx + c)] = tiny.at<std::uint8_t>(r, c);
    }
  }
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  double norm2 = 0;
  for (float& v : d) {
    v = static_cast<float>(v - mean);
    norm2 += static_cast<double>(v) * v;
  }
  if (norm2 > 0) {
    const float inv = static_cast<float>(1.0 / std::sqrt(norm2));
    for (float& v : d) v *= inv;
  }
  return d;
}

Expected<RetrievalIndex> BuildRetrievalIndex(const Dataset& dataset, bool quiet) {
  auto frames = dataset.ListFrames(Split::kTrain);
  if (!frames) return frames.error();
  RetrievalIndex index;
  index.entries.resize(frames->size());
  std::vector<std::string> errors(frames->size());
  Progress progress("index training frames", frames->size(), quiet);
  tbb::parallel_for(std::size_t{0}, frames->size(), [&](std::size_t i) {
    const FrameId& frame = (*frames)[i];
    auto pose = ReadPoseMatrixFile(dataset.PosePath(frame));
    auto color = ReadColorImage(dataset.ColorPath(frame));
    if (!pose) errors[i] = pose.message();
    if (!color) errors[i] = color.message();
    if (pose && color) index.entries[i] = {frame, *pose, TinyImageDescriptor(*color)};
    progress.Advance();
  });
  progress.Finish();
  for (const std::string& e : errors) {
    if (!e.empty()) return Error{e};
  }
  return index;
}

std::vector<RetrievalMatch> NearestTrainingFrames(const RetrievalIndex& index, int scene,
                                                  const std::vector<float>& descriptor, int k) {
  std::vector<RetrievalMatch> matches;
  for (std::size_t i = 0; i < index.entries.size(); ++i) {
    const RetrievalIndex::Entry& e = index.entries[i];
    if (e.frame.sequence.scene != scene || e.descriptor.size() != descriptor.size()) continue;
    double dot = 0;
    for (std::size_t j = 0; j < descriptor.size(); ++j) {
      dot += static_cast<double>(descriptor[j]) * e.descriptor[j];
    }
    matches.push_back({i, dot});
  }
  const std::size_t keep = std::min(matches.size(), static_cast<std::size_t>(std::max(k, 0)));
  std::partial_sort(matches.begin(), matches.begin() + static_cast<std::ptrdiff_t>(keep),
                    matches.end(), [](const RetrievalMatch& a, const RetrievalMatch& b) {
                      return a.similarity != b.similarity ? a.similarity > b.similarity
                                                          : a.entry < b.entry;
                    });
  matches.resize(keep);
  return matches;
}

Pose AveragePoses(const std::vector<Pose>& poses, const std::vector<double>& weights) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  double total = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const double w = weights[i];
    centre += w * poses[i].translation;
    const Eigen::Vector4d q = poses[i].rotation.coeffs();  // x y z w
    m += w * q * q.transpose();
    total += w;
  }
  Pose average;
  average.translation = centre / total;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(m);
  const Eigen::Vector4d q = solver.eigenvectors().col(3);  // largest eigenvalue last
  average.rotation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized();
  return average;
}

}  // namespace rio10
