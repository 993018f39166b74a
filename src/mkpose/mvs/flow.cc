#include "mkpose/mvs/flow.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <exception>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <stdexcept>
#include <thread>

#include "mkpose/geometry/camera.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

void FlowOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".algorithm", &algorithm,
         "dense optical flow: dis (fast CPU) or farneback (the paper's era)",
         {"dis", "farneback"});
  r->Add(prefix + ".dis_preset", &dis_preset, "DIS preset",
         {"ultrafast", "fast", "medium"});
  r->Add(prefix + ".dis_finest_scale", &dis_finest_scale,
         "DIS finest pyramid level, 0 = full resolution (-1: the preset's)");
  r->Add(prefix + ".dis_spatial_propagation", &dis_spatial_propagation,
         "DIS spatial propagation of good flow vectors (OpenCV's default)");
  r->Add(prefix + ".farneback_levels", &farneback_levels, "Farneback pyramid levels");
  r->Add(prefix + ".farneback_winsize", &farneback_winsize,
         "Farneback averaging window, px");
  r->Add(prefix + ".farneback_iterations", &farneback_iterations,
         "Farneback iterations per level");
  r->Add(prefix + ".dis_prescale", &dis_prescale,
         "give DIS images already at its finest pyramid level (same flow, less work)");
  r->Add(prefix + ".half_resolution", &half_resolution,
         "compute the flow on half-size images and scale it back (speed)");
  r->Add(prefix + ".max_chain_frames", &max_chain_frames,
         "frames kept per camera chain (sec. 3: chains of 2-3 flow frames)");
  r->Add(prefix + ".roi", &roi,
         "compute the flow only where the foreground projects (speed; false: whole images)");
  r->Add(prefix + ".roi_margin_px", &roi_margin_px,
         "margin around the flow's region of interest, px");
}

bool FlowOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION(algorithm == "dis" || algorithm == "farneback", algorithm,
                      "dis or farneback");
  MKPOSE_CHECK_OPTION(
      dis_preset == "ultrafast" || dis_preset == "fast" || dis_preset == "medium",
      dis_preset, "ultrafast, fast or medium");
  MKPOSE_CHECK_OPTION_GE(dis_finest_scale, -1);
  MKPOSE_CHECK_OPTION_LE(dis_finest_scale, 4);
  MKPOSE_CHECK_OPTION_GE(farneback_levels, 0);
  MKPOSE_CHECK_OPTION_GE(farneback_winsize, 3);
  MKPOSE_CHECK_OPTION_GE(farneback_iterations, 1);
  MKPOSE_CHECK_OPTION_GE(max_chain_frames, 2);
  MKPOSE_CHECK_OPTION_GE(roi_margin_px, 0);
  return true;
}

namespace {
// The smallest flow region, in full-resolution pixels: DIS needs a few
// pyramid levels above its finest scale (2 for ultrafast) to work at all.
constexpr int kMinRoi = 128;

// One flow image: CV_32FC2 displacements (working pixels) of the pixels of
// `rect` (working pixels); empty rect: no pixel has a flow.
struct RoiFlow {
  cv::Mat flow;
  cv::Rect rect;
  bool whole = true;  // rect is the whole image (no region check)
};

cv::Rect Union(const cv::Rect& a, const cv::Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return a | b;
}
}  // namespace

struct FlowChain::Impl {
  FlowOptions options;
  cv::Ptr<cv::DISOpticalFlow> dis;
  std::deque<int64_t> ids;
  std::deque<RoiFlow> flows;  // at working size; flows[i]: ids[i] -> ids[i+1]
  cv::Mat last;               // last grey frame at working size
  cv::Rect last_roi;          // its region of interest, working pixels (may be whole)
  int width = 0, height = 0;  // full-resolution size
  float sx = 1, sy = 1;       // full / working size
  int prescale_halvings = 0;  // dis_prescale: times each image is halved first

  int IndexOf(int64_t id) const {
    for (size_t i = 0; i < ids.size(); ++i)
      if (ids[i] == id) return static_cast<int>(i);
    return -1;
  }

  cv::Mat Flow(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat flow;
    if (options.algorithm == "dis") {
      dis->calc(a, b, flow);
    } else {
      cv::calcOpticalFlowFarneback(a, b, flow, 0.5, options.farneback_levels,
                                   options.farneback_winsize,
                                   options.farneback_iterations, 5, 1.2, 0);
    }
    return flow;
  }

  // The flow from `a` to `b` (working size) on the union of both regions (a
  // region that is the whole image: the whole image).
  RoiFlow FlowInRegion(const cv::Mat& a, const cv::Rect& roi_a, const cv::Mat& b,
                       const cv::Rect& roi_b) {
    const cv::Rect image(0, 0, a.cols, a.rows);
    RoiFlow f;
    f.rect = image;
    if (roi_a == image || roi_b == image) {
      f.flow = Flow(a, b);
      return f;
    }
    cv::Rect r = Union(roi_a, roi_b);
    f.whole = false;
    if (r.empty()) {  // nothing of interest in either frame
      f.rect = r;
      return f;
    }
    const int margin = static_cast<int>(std::ceil(options.roi_margin_px / std::max(sx, sy)));
    r = cv::Rect(r.x - margin, r.y - margin, r.width + 2 * margin, r.height + 2 * margin);
    // At least kMinRoi square, moved inside the image (it keeps covering the
    // part of the grown union that lies in the image).
    const int min_w = static_cast<int>(std::ceil(kMinRoi / sx));
    const int min_h = static_cast<int>(std::ceil(kMinRoi / sy));
    const int w = std::min(a.cols, std::max(r.width, min_w));
    const int h = std::min(a.rows, std::max(r.height, min_h));
    const int x = std::clamp(r.x - (w - r.width) / 2, 0, a.cols - w);
    const int y = std::clamp(r.y - (h - r.height) / 2, 0, a.rows - h);
    f.rect = cv::Rect(x, y, w, h);
    f.whole = f.rect == image;
    f.flow = f.whole ? Flow(a, b) : Flow(a(f.rect).clone(), b(f.rect).clone());
    return f;
  }

  // One bilinear step: full-resolution pixel -> displaced pixel; false when
  // the pixel is outside the flow's region.
  bool Step(const RoiFlow& rf, Eigen::Vector2f* uv) const {
    const cv::Mat& flow = rf.flow;
    float x = (uv->x() + 0.5f) / sx - 0.5f;
    float y = (uv->y() + 0.5f) / sy - 0.5f;
    if (!rf.whole) {
      x -= static_cast<float>(rf.rect.x);
      y -= static_cast<float>(rf.rect.y);
      if (flow.empty() || x < -0.5f || y < -0.5f || x >= flow.cols - 0.5f ||
          y >= flow.rows - 0.5f)
        return false;
    }
    x = std::clamp(x, 0.0f, flow.cols - 1.0f);
    y = std::clamp(y, 0.0f, flow.rows - 1.0f);
    const int x0 = std::min(static_cast<int>(x), flow.cols - 1);
    const int y0 = std::min(static_cast<int>(y), flow.rows - 1);
    const int x1 = std::min(x0 + 1, flow.cols - 1), y1 = std::min(y0 + 1, flow.rows - 1);
    const float fx = x - x0, fy = y - y0;
    const cv::Vec2f* r0 = flow.ptr<cv::Vec2f>(y0);
    const cv::Vec2f* r1 = flow.ptr<cv::Vec2f>(y1);
    const cv::Vec2f f = (r0[x0] * (1 - fx) + r0[x1] * fx) * (1 - fy) +
                        (r1[x0] * (1 - fx) + r1[x1] * fx) * fy;
    uv->x() += f[0] * sx;
    uv->y() += f[1] * sy;
    return true;
  }

  // A full-resolution region of interest in working pixels (whole: nullptr or off).
  cv::Rect WorkingRoi(const PixelRect& roi) const {
    if (roi.empty()) return {};
    const int x0 = static_cast<int>(std::floor(roi.x / sx));
    const int y0 = static_cast<int>(std::floor(roi.y / sy));
    const int x1 = static_cast<int>(std::ceil((roi.x + roi.width) / sx));
    const int y1 = static_cast<int>(std::ceil((roi.y + roi.height) / sy));
    return cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }

  bool Inside(const Eigen::Vector2f& uv) const {
    return uv.x() >= -0.5f && uv.y() >= -0.5f && uv.x() < width - 0.5f &&
           uv.y() < height - 0.5f;
  }
};

FlowChain::FlowChain(const FlowOptions& options) : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.Check(&why)) throw OptionError("mvs.flow: " + why);
  impl_->options = options;
  if (options.algorithm == "dis") {
    const int preset = options.dis_preset == "ultrafast"
                           ? cv::DISOpticalFlow::PRESET_ULTRAFAST
                       : options.dis_preset == "fast" ? cv::DISOpticalFlow::PRESET_FAST
                                                      : cv::DISOpticalFlow::PRESET_MEDIUM;
    impl_->dis = cv::DISOpticalFlow::create(preset);
    impl_->dis->setUseSpatialPropagation(options.dis_spatial_propagation);
    if (options.dis_finest_scale >= 0)
      impl_->dis->setFinestScale(options.dis_finest_scale);
    if (options.dis_prescale && !options.half_resolution) {
      impl_->prescale_halvings = impl_->dis->getFinestScale();
      impl_->dis->setFinestScale(0);
    }
  }
}

FlowChain::~FlowChain() = default;
FlowChain::FlowChain(FlowChain&&) noexcept = default;
FlowChain& FlowChain::operator=(FlowChain&&) noexcept = default;

void FlowChain::Push(int64_t frame_id, const ImageU8& grey, const PixelRect* roi) {
  Impl& m = *impl_;
  if (grey.empty() || (grey.channels != 1 && grey.channels != 3) ||
      grey.data.size() != static_cast<size_t>(grey.width) * grey.height * grey.channels)
    throw std::invalid_argument(
        "FlowChain::Push: image must be a non-empty 1- or 3-channel image");
  if (grey.width < 16 || grey.height < 16)
    throw std::invalid_argument("FlowChain::Push: image smaller than 16x16");
  if (!m.ids.empty() && (grey.width != m.width || grey.height != m.height))
    throw std::invalid_argument(
        "FlowChain::Push: image size " + std::to_string(grey.width) + "x" +
        std::to_string(grey.height) + " differs from the chain's " +
        std::to_string(m.width) + "x" + std::to_string(m.height));
  if (!m.ids.empty() && frame_id <= m.ids.back()) Clear();
  cv::Mat src(grey.height, grey.width, grey.channels == 1 ? CV_8UC1 : CV_8UC3,
              const_cast<uint8_t*>(grey.data.data()));
  cv::Mat g;
  if (grey.channels == 3)
    cv::cvtColor(src, g, cv::COLOR_RGB2GRAY);
  else
    g = src.clone();
  if (m.options.half_resolution) {
    cv::Mat small;
    cv::resize(g, small, cv::Size(g.cols / 2, g.rows / 2), 0, 0, cv::INTER_AREA);
    g = small;
  }
  for (int k = 0; k < m.prescale_halvings; ++k) {
    cv::Mat small;
    cv::resize(g, small, cv::Size(g.cols / 2, g.rows / 2), 0, 0, cv::INTER_AREA);
    g = small;
  }
  m.width = grey.width;
  m.height = grey.height;
  m.sx = static_cast<float>(grey.width) / g.cols;
  m.sy = static_cast<float>(grey.height) / g.rows;
  const bool whole = roi == nullptr || !m.options.roi;
  const cv::Rect working_roi = whole ? cv::Rect(0, 0, g.cols, g.rows) : m.WorkingRoi(*roi);
  if (!m.ids.empty())
    m.flows.push_back(m.FlowInRegion(m.last, m.last_roi, g, working_roi));
  m.ids.push_back(frame_id);
  m.last = g;
  m.last_roi = working_roi;
  while (static_cast<int>(m.ids.size()) > m.options.max_chain_frames) {
    m.ids.pop_front();
    m.flows.pop_front();
  }
}

void FlowChain::DropBefore(int64_t frame_id) {
  Impl& m = *impl_;
  while (!m.ids.empty() && m.ids.front() < frame_id) {
    m.ids.pop_front();
    if (!m.flows.empty()) m.flows.pop_front();
  }
  if (m.ids.empty()) Clear();
}

void FlowChain::Clear() {
  impl_->ids.clear();
  impl_->flows.clear();
  impl_->last.release();
  impl_->last_roi = cv::Rect();
}

bool FlowChain::Has(int64_t frame_id) const { return impl_->IndexOf(frame_id) >= 0; }
int64_t FlowChain::latest_frame() const {
  return impl_->ids.empty() ? -1 : impl_->ids.back();
}
int FlowChain::num_frames() const { return static_cast<int>(impl_->ids.size()); }
int FlowChain::width() const { return impl_->width; }
int FlowChain::height() const { return impl_->height; }

int FlowChain::FlowFramesFrom(int64_t frame_id) const {
  const int i = impl_->IndexOf(frame_id);
  return i < 0 ? -1 : static_cast<int>(impl_->ids.size()) - 1 - i;
}

int FlowChain::Move(int64_t frame_id, Eigen::Vector2f* uv) const {
  const Impl& m = *impl_;
  const int first = m.IndexOf(frame_id);
  if (first < 0 || !m.Inside(*uv)) return -1;
  for (size_t i = first; i < m.flows.size(); ++i) {
    if (!m.Step(m.flows[i], uv) || !m.Inside(*uv)) return -1;
  }
  return static_cast<int>(m.flows.size()) - first;
}

int FlowChain::MoveAll(int64_t frame_id, std::vector<Eigen::Vector2f>* uv,
                       std::vector<uint8_t>* valid) const {
  const Impl& m = *impl_;
  const int first = m.IndexOf(frame_id);
  valid->assign(uv->size(), first < 0 ? 0 : 1);
  if (first < 0) return -1;
  for (size_t k = 0; k < uv->size(); ++k) {
    Eigen::Vector2f& p = (*uv)[k];
    if (!m.Inside(p)) {
      (*valid)[k] = 0;
      continue;
    }
    for (size_t i = first; i < m.flows.size(); ++i) {
      if (!m.Step(m.flows[i], &p) || !m.Inside(p)) {
        (*valid)[k] = 0;
        break;
      }
    }
  }
  return static_cast<int>(m.flows.size()) - first;
}

Image<float> FlowChain::FlowImage(int i) const {
  const Impl& m = *impl_;
  if (i < 0 || i >= static_cast<int>(m.flows.size()))
    throw std::out_of_range("FlowChain::FlowImage: no flow " + std::to_string(i));
  const RoiFlow& rf = m.flows[i];
  cv::Mat f = rf.flow;
  if (!rf.whole) {  // zero outside the region
    const int cols = static_cast<int>(std::lround(m.width / m.sx));
    const int rows = static_cast<int>(std::lround(m.height / m.sy));
    cv::Mat full(rows, cols, CV_32FC2, cv::Scalar(0, 0));
    if (!rf.flow.empty()) rf.flow.copyTo(full(rf.rect));
    f = full;
  }
  if (f.cols != m.width || f.rows != m.height) {
    cv::Mat up;
    cv::resize(f, up, cv::Size(m.width, m.height), 0, 0, cv::INTER_LINEAR);
    std::vector<cv::Mat> ch;
    cv::split(up, ch);
    ch[0] *= m.sx;
    ch[1] *= m.sy;
    cv::merge(ch, f);
  }
  Image<float> out(m.width, m.height, 2);
  for (int v = 0; v < m.height; ++v) {
    const float* r = f.ptr<float>(v);
    std::copy(r, r + 2 * m.width, out.row(v));
  }
  return out;
}

PixelRect ProjectedBounds(const std::vector<Eigen::Vector3f>& points,
                          const CameraModel& camera, const Eigen::Isometry3d& camera_from_world,
                          int stride) {
  // Beyond this the 5-parameter polynomial may fold back into the image.
  constexpr double kMaxTan = 1.2;
  const Eigen::Matrix3f R = camera_from_world.linear().cast<float>();
  const Eigen::Vector3f t = camera_from_world.translation().cast<float>();
  double u0 = std::numeric_limits<double>::infinity(), v0 = u0, u1 = -u0, v1 = -u0;
  bool any = false;
  const size_t step = static_cast<size_t>(std::max(1, stride));
  for (size_t i = 0; i < points.size(); i += step) {
    const Eigen::Vector3f c = R * points[i] + t;
    if (!(c.z() > 0.05f)) continue;  // behind (or at) the camera
    const double x = c.x() / c.z(), y = c.y() / c.z();
    any = true;
    if (x < -kMaxTan) u0 = -1e9;
    if (x > kMaxTan) u1 = 1e9;
    if (y < -kMaxTan) v0 = -1e9;
    if (y > kMaxTan) v1 = 1e9;
    if (std::abs(x) > kMaxTan || std::abs(y) > kMaxTan) continue;
    const Eigen::Vector2d uv = camera.DistortNormalized({x, y});
    u0 = std::min(u0, uv.x());
    u1 = std::max(u1, uv.x());
    v0 = std::min(v0, uv.y());
    v1 = std::max(v1, uv.y());
  }
  if (!any || !(u1 >= u0) || !(v1 >= v0)) return {};
  const int x0 = static_cast<int>(std::clamp(std::floor(u0), 0.0, double(camera.width)));
  const int y0 = static_cast<int>(std::clamp(std::floor(v0), 0.0, double(camera.height)));
  const int x1 = static_cast<int>(std::clamp(std::ceil(u1) + 1, 0.0, double(camera.width)));
  const int y1 = static_cast<int>(std::clamp(std::ceil(v1) + 1, 0.0, double(camera.height)));
  if (x1 <= x0 || y1 <= y0) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

void PushAll(const std::vector<FlowChain*>& chains, int64_t frame_id,
             const std::vector<const ImageU8*>& greys, int num_threads,
             const std::vector<PixelRect>& rois) {
  if (!rois.empty() && rois.size() != chains.size())
    throw std::invalid_argument("PushAll: " + std::to_string(chains.size()) +
                                " chains but " + std::to_string(rois.size()) + " regions");
  auto push = [&](int k) {
    chains[k]->Push(frame_id, *greys[k], rois.empty() ? nullptr : &rois[k]);
  };
  if (chains.size() != greys.size())
    throw std::invalid_argument("PushAll: " + std::to_string(chains.size()) +
                                " chains but " + std::to_string(greys.size()) +
                                " images");
  for (size_t k = 0; k < chains.size(); ++k)
    if (chains[k] == nullptr || greys[k] == nullptr)
      throw std::invalid_argument("PushAll: null chain or image " + std::to_string(k));
  const int n = static_cast<int>(chains.size());
  const int threads = std::max(1, std::min(num_threads, n));
  if (threads == 1) {
    for (int k = 0; k < n; ++k) push(k);
    return;
  }
  std::vector<std::exception_ptr> errors(threads);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      try {
        for (int k = t; k < n; k += threads) push(k);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace mkpose
