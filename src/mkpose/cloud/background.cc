#include "mkpose/cloud/background.h"

#if defined(__SSE2__)
#include <emmintrin.h>  // SSE2: part of every x86-64
#endif

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/options.h"

namespace mkpose {

namespace {
// Weight cap of the background's running mean: it follows slow drift.
constexpr int kMaxMeanSamples = 64;
constexpr uint8_t kNearer = 1;  // clearly nearer than a background seen before
constexpr uint8_t kBeyond = 2;  // beyond an in-cell background, or none seen yet
constexpr uint8_t kAtBg = 3;    // at an in-cell background: a still subject, or a table
// History flags of a pixel in the last frame set.
constexpr uint8_t kWasFg = 1;    // foreground
constexpr uint8_t kStillFg = 2;  // foreground while at an in-cell background
}  // namespace

void BackgroundOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".init_frames", &init_frames,
         "frames before the background model is trusted ([12]: first frames)");
  r->Add(prefix + ".stable_frames", &stable_frames,
         "times a farther depth is seen before it becomes the background");
  r->Add(prefix + ".noise_coeff", &noise_coeff,
         "Kinect noise sigma_z = coeff * z^2, m^-1 (Khoshelham & Elberink 2012)");
  r->Add(prefix + ".margin_sigmas", &margin_sigmas,
         "foreground is nearer than the background by this many sigma_z");
  r->Add(prefix + ".min_margin_m", &min_margin_m,
         "lower bound of the foreground margin, m");
  cell.Register(r, prefix + ".cell");
  r->Add(prefix + ".grow", &grow,
         "grow foreground into pixels whose background lies in the work cell");
  r->Add(prefix + ".grow_jump_sigmas", &grow_jump_sigmas,
         "region growing: max depth step between 4-neighbours, in sigma_z");
  r->Add(prefix + ".grow_min_jump_m", &grow_min_jump_m,
         "region growing: lower bound of the depth step, m");
  r->Add(prefix + ".seed_min_neighbours", &seed_min_neighbours,
         "a seed has at least this many clearly-nearer 4-neighbours");
  r->Add(prefix + ".discovery_frames", &discovery_frames,
         "frame sets after the first seeds during which still parts are grown into");
  r->Add(prefix + ".scene_frames", &scene_frames,
         "frame sets out of the foreground at an in-cell background before it is "
         "scene and never grown into (0: off)");
  r->Add(prefix + ".vector_pass", &vector_pass,
         "settled pixels at their background four at a time (SSE2, same answer); "
         "false: one by one, the reference");
}

bool BackgroundOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION_GE(init_frames, 0);
  MKPOSE_CHECK_OPTION_GE(stable_frames, 1);
  MKPOSE_CHECK_OPTION_LE(stable_frames, 255);
  MKPOSE_CHECK_OPTION_GE(noise_coeff, 0.0);
  MKPOSE_CHECK_OPTION_GE(margin_sigmas, 0.0);
  MKPOSE_CHECK_OPTION_GT(min_margin_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(grow_jump_sigmas, 0.0);
  MKPOSE_CHECK_OPTION_GT(grow_min_jump_m, 0.0);
  MKPOSE_CHECK_OPTION_GE(seed_min_neighbours, 0);
  MKPOSE_CHECK_OPTION_LE(seed_min_neighbours, 4);
  MKPOSE_CHECK_OPTION_GE(discovery_frames, 0);
  MKPOSE_CHECK_OPTION_GE(scene_frames, 0);
  MKPOSE_CHECK_OPTION_LE(scene_frames, 255);
  return cell.Check(why);
}

MinimumBackground::MinimumBackground(const BackgroundOptions& options,
                                     const KinectCalibration& calibration)
    : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw OptionError("background: " + why);
  projector_ = ViewProjector(calibration);
  width_ = projector_.width();
  height_ = projector_.height();
  const size_t n = static_cast<size_t>(width_) * height_;
  bg_m_.assign(n, 0.f);
  bg_n_.assign(n, 0);
  state_.assign(n, PixelState());
  settled_.assign(n, 0);
  status_.assign(n, 0);
  still_.assign(n, 0);
  next_still_.assign(n, 0);
  inv_count_.resize(256);
  for (int m = 1; m < 256; ++m) inv_count_[m] = 1.f / static_cast<float>(m);
}

void MinimumBackground::CheckSize(const ImageF& depth_m) const {
  if (depth_m.width != width_ || depth_m.height != height_ || depth_m.channels != 1)
    throw InputError("depth image", "size " + std::to_string(depth_m.width) + "x" +
                                        std::to_string(depth_m.height) + "x" +
                                        std::to_string(depth_m.channels) +
                                        ", the model is " + std::to_string(width_) + "x" +
                                        std::to_string(height_) + "x1");
}

void MinimumBackground::Settle(int i) const {
  const PixelState& s = state_[i];
  const_cast<uint8_t&>(settled_[i]) =
      bg_n_[i] > 0 && (s.structural || s.scene_n >= SceneLimit());
}

void MinimumBackground::UpdatePixel(int i, float d, float margin, PixelState* s) const {
  float* bg_m = const_cast<float*>(bg_m_.data()) + i;
  uint8_t* bg_n = const_cast<uint8_t*>(bg_n_.data()) + i;
  const float bg = *bg_m;
  const WorkCell& cell = options_.cell;
  if (bg == 0.f) {
    // The first depth seen is the background until a farther one is stable:
    // a provisional background that may be the subject (see the header).
    *bg_m = d;
    *bg_n = 1;
    s->scene_n = 0;
    s->structural = !cell.Contains(projector_.WorldPoint(i, d));
  } else if (std::abs(d - bg) <= margin) {
    // Supports the background: refine its mean.
    const int m = std::min<int>(*bg_n + 1, kMaxMeanSamples);
    *bg_n = static_cast<uint8_t>(m);
    *bg_m = bg + (d - bg) * inv_count_[m];
  } else if (d > bg + margin) {
    // Farther than the background: a candidate until seen `stable` times.
    const float k_margin =
        static_cast<float>(options_.margin_sigmas * options_.noise_coeff);
    const float min_margin = static_cast<float>(options_.min_margin_m);
    float cand = s->cand_m;
    const float cand_margin = std::max(min_margin, k_margin * cand * cand);
    if (cand == 0.f || d > cand + cand_margin) {
      cand = d;
      s->cand_n = 1;
    } else if (d >= cand - cand_margin) {
      const int m = s->cand_n + 1;
      s->cand_n = static_cast<uint8_t>(m);
      cand += (d - cand) * inv_count_[m];
    }
    s->cand_m = cand;
    if (s->cand_n >= options_.stable_frames) {
      *bg_m = cand;
      *bg_n = static_cast<uint8_t>(std::min<int>(s->cand_n, kMaxMeanSamples));
      s->scene_n = 0;  // a new background: no evidence yet of what it is
      s->cand_m = 0.f;
      s->cand_n = 0;
      s->structural = !cell.Contains(projector_.WorldPoint(i, cand));
    }
  }
  // Nearer than the background: foreground, the model does not move.
  Settle(i);
}

template <bool kClassify, bool kUpdate>
void MinimumBackground::Pass(const ImageF& depth_m, ImageU8* mask) const {
  const float k_margin =
      static_cast<float>(options_.margin_sigmas * options_.noise_coeff);
  const float min_margin = static_cast<float>(options_.min_margin_m);
  const WorkCell& cell = options_.cell;
  const int n = width_ * height_;
  const float* depth = depth_m.data.data();
  uint8_t* status = status_.data();
  // Pass is const for Foreground(); only Update()/Apply() (kUpdate) write the state.
  PixelState* state = const_cast<PixelState*>(state_.data());
  const int scene_frames = SceneLimit();
  if (kClassify) {
    std::fill(status_.begin(), status_.end(), 0);
    candidates_.clear();
  }
  float* bg_m = const_cast<float*>(bg_m_.data());
  const uint8_t* settled = settled_.data();
  auto pixel = [&](int i) {
    const float d = depth[i];
    if (!(d > 0.f)) return;  // invalid: no evidence either way
    PixelState& s = state[i];
    const float bg = bg_m[i];
    const float margin = std::max(min_margin, k_margin * bg * bg);
    if (kClassify) {
      // Nearer than the background (or none seen yet), or at or beyond a
      // background that may have been the subject; either only in the cell.
      uint8_t st = 0;
      if (bg == 0.f)
        st = kBeyond;  // seen for the first time (e.g. out of a limb's projector shadow)
      else if (d < bg - margin)
        st = kNearer;
      else if (d > bg + margin)
        st = s.structural ? 0 : kBeyond;
      else if (!s.structural && s.scene_n < scene_frames)
        st = kAtBg;  // a background known to be scene is no candidate
      if (st != 0 && cell.Contains(projector_.WorldPoint(i, d))) {
        status[i] = st;
        candidates_.push_back(i);
      }
    }
    if (kUpdate) UpdatePixel(i, d, margin, &s);
  };
  int i = 0;
  vector_pixels_ = 0;
#if defined(__SSE2__)
  // Four settled pixels at their background (or invalid): no candidate, and
  // the update is the running mean, the same float operations as
  // UpdatePixel's in SSE2 lanes (1 / m by division is the table's 1.f / m).
  // The rest go one by one (and every pixel where SSE2 is not available).
  uint8_t* bg_n = const_cast<uint8_t*>(bg_n_.data());
  const __m128 v_zero = _mm_setzero_ps(), v_one = _mm_set1_ps(1.f);
  const __m128 v_k = _mm_set1_ps(k_margin), v_min = _mm_set1_ps(min_margin);
  const __m128 v_abs = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const __m128i v_cap = _mm_set1_epi8(static_cast<char>(kMaxMeanSamples));
  const __m128i v_one8 = _mm_set1_epi8(1);
  for (; options_.vector_pass && i + 4 <= n; i += 4) {
    uint32_t four;
    std::memcpy(&four, settled + i, 4);
    if (four == 0x01010101u) {
      const __m128 d = _mm_loadu_ps(depth + i);
      const __m128 bg = _mm_loadu_ps(bg_m + i);
      const __m128 margin = _mm_max_ps(_mm_mul_ps(_mm_mul_ps(v_k, bg), bg), v_min);
      const __m128 diff = _mm_sub_ps(d, bg);
      const __m128 valid = _mm_cmpgt_ps(d, v_zero);
      // At the background as the classification sees it (neither nearer nor
      // beyond) and as UpdatePixel() does (|d - bg| <= margin).
      const __m128 at = _mm_and_ps(
          _mm_cmple_ps(_mm_and_ps(diff, v_abs), margin),
          _mm_and_ps(_mm_cmpge_ps(d, _mm_sub_ps(bg, margin)),
                     _mm_cmple_ps(d, _mm_add_ps(bg, margin))));
      // Every lane invalid or at its background.
      if (_mm_movemask_ps(_mm_or_ps(at, _mm_andnot_ps(valid, v_abs))) == 0xF) {
        if (kUpdate) {
          uint32_t counts;
          std::memcpy(&counts, bg_n + i, 4);
          // m = min(n + 1, 64) per lane, and n itself where the depth is invalid.
          const __m128i n8 = _mm_cvtsi32_si128(static_cast<int>(counts));
          const __m128i m8 = _mm_min_epu8(_mm_adds_epu8(n8, v_one8), v_cap);
          const __m128i valid16 = _mm_packs_epi32(_mm_castps_si128(valid), _mm_setzero_si128());
          const __m128i valid8 = _mm_packs_epi16(valid16, _mm_setzero_si128());
          const __m128i next8 =
              _mm_or_si128(_mm_and_si128(valid8, m8), _mm_andnot_si128(valid8, n8));
          const uint32_t next = static_cast<uint32_t>(_mm_cvtsi128_si32(next8));
          std::memcpy(bg_n + i, &next, 4);
          const __m128i m16 = _mm_unpacklo_epi8(m8, _mm_setzero_si128());
          const __m128 m = _mm_cvtepi32_ps(_mm_unpacklo_epi16(m16, _mm_setzero_si128()));
          const __m128 mean = _mm_add_ps(bg, _mm_mul_ps(diff, _mm_div_ps(v_one, m)));
          _mm_storeu_ps(bg_m + i,
                        _mm_or_ps(_mm_and_ps(valid, mean), _mm_andnot_ps(valid, bg)));
        }
        vector_pixels_ += 4;
        continue;
      }
    }
    for (int j = i; j < i + 4; ++j) pixel(j);
  }
#endif
  for (; i < n; ++i) pixel(i);
  if (kClassify) Grow(depth_m, mask);
}

void MinimumBackground::Grow(const ImageF& depth_m, ImageU8* mask) const {
  const int w = width_, h = height_, n = w * h;
  mask->width = w;
  mask->height = h;
  mask->channels = 1;
  mask->data.assign(n, 0);
  uint8_t* out = mask->data.data();
  const uint8_t* status = status_.data();
  const int min_nb = options_.seed_min_neighbours;
  queue_.clear();
  // Seeds, in pixel order (the result does not depend on the order anyway: it
  // is the union of the seeds' connected components).
  const std::vector<uint8_t>& still = StillHistory();
  nearer_seeds_ = 0;
  for (int i : candidates_) {
    if (status[i] == kAtBg && options_.grow && (still[i] & kStillFg)) {
      // A still part found before stays found (a subject that stops moving).
      out[i] = kMaskForeground;
      queue_.push_back(i);
      continue;
    }
    if (status[i] != kNearer) continue;
    const int u = i % w, v = i / w;
    int nb = 0;
    nb += u > 0 && status[i - 1] == kNearer;
    nb += u + 1 < w && status[i + 1] == kNearer;
    nb += v > 0 && status[i - w] == kNearer;
    nb += v + 1 < h && status[i + w] == kNearer;
    if (nb >= min_nb) {
      out[i] = kMaskForeground;
      queue_.push_back(i);
      ++nearer_seeds_;
    }
  }
  GrowFromQueue(depth_m, mask);
}

int MinimumBackground::GrowFromQueue(const ImageF& depth_m, ImageU8* mask) const {
  const int w = width_, h = height_;
  uint8_t* out = mask->data.data();
  const uint8_t* status = status_.data();
  const float* depth = depth_m.data.data();
  const float c = static_cast<float>(options_.noise_coeff);
  const float k_jump = static_cast<float>(options_.grow_jump_sigmas) * c;
  const float min_jump = static_cast<float>(options_.grow_min_jump_m);
  const bool grow = options_.grow;
  const int seeds = static_cast<int>(queue_.size());
  // While the still subject is being discovered (the first frame sets with
  // seeds), pixels at an in-cell background join freely; later only those
  // that were still foreground the frame set before: a hand that comes near a
  // table does not make the table foreground.
  const bool discovery = discovery_end_ < 0 || frames_ < discovery_end_;
  const std::vector<uint8_t>& still = StillHistory();
  // Breadth-first over depth-continuous candidates.
  for (size_t head = 0; head < queue_.size(); ++head) {
    const int i = queue_[head];
    const int u = i % w, v = i / w;
    const float d = depth[i];
    const float jump = std::max(min_jump, k_jump * d * d);
    const int nbs[4] = {u > 0 ? i - 1 : -1, u + 1 < w ? i + 1 : -1, v > 0 ? i - w : -1,
                        v + 1 < h ? i + w : -1};
    for (int j : nbs) {
      if (j < 0 || out[j] || status[j] == 0) continue;
      if (status[j] != kNearer && !grow) continue;
      // Any foreground before at this pixel, or where the foreground of all
      // views was the frame set before (a turning body shows new surface).
      if (status[j] == kAtBg && !discovery && !still[j] &&
          !(previous_ != nullptr &&
            previous_->Occupied(projector_.WorldPoint(j, depth[j]))))
        continue;
      if (std::abs(depth[j] - d) > jump) continue;
      out[j] = kMaskForeground;
      queue_.push_back(j);
    }
  }
  return static_cast<int>(queue_.size()) - seeds;
}

int MinimumBackground::Extend(const ImageF& depth_m, const OccupancyGrid& foreground,
                              ImageU8* mask, std::vector<int32_t>* added) {
  CheckSize(depth_m);
  if (mask->width != width_ || mask->height != height_ || mask->channels != 1)
    throw InputError("foreground mask", "not of this model's size");
  const float* depth = depth_m.data.data();
  uint8_t* out = mask->data.data();
  // The decisions of the pass that made `mask`: Apply() counted it already.
  const uint8_t* status = status_.data();
  --frames_;
  const bool discovery = discovery_end_ < 0 || frames_ < discovery_end_;
  const std::vector<uint8_t>& still = StillHistory();
  queue_.clear();
  for (int i : candidates_) {
    if (out[i]) continue;
    if (status[i] == kAtBg && !discovery && !still[i]) continue;
    if (!foreground.Occupied(projector_.WorldPoint(i, depth[i]))) continue;
    out[i] = kMaskForeground;
    queue_.push_back(i);
  }
  GrowFromQueue(depth_m, mask);
  ++frames_;
  for (int i : queue_) {
    if (!next_still_[i]) flagged_.push_back(i);
    next_still_[i] |= status[i] == kAtBg ? kWasFg | kStillFg : kWasFg;
  }
  if (added != nullptr) added->insert(added->end(), queue_.begin(), queue_.end());
  return static_cast<int>(queue_.size());
}

void MinimumBackground::Update(const ImageF& depth_m) {
  CheckSize(depth_m);
  Pass<false, true>(depth_m, nullptr);
  ++frames_;
}

void MinimumBackground::Foreground(const ImageF& depth_m, ImageU8* mask) const {
  CheckSize(depth_m);
  Pass<true, false>(depth_m, mask);
}

const std::vector<uint8_t>& MinimumBackground::StillHistory() const {
  return pending_ ? next_still_ : still_;
}

void MinimumBackground::Apply(const ImageF& depth_m, ImageU8* mask) {
  CheckSize(depth_m);
  if (pending_) {
    still_.swap(next_still_);
    flagged_.swap(last_flagged_);
    pending_ = false;
  }
  // Scene evidence of the last frame set, whose mask is final now (Extend()
  // included): its pixels at an in-cell background left out of the
  // foreground, counted from the view's first seeds on.
  if (options_.scene_frames > 0 && discovery_end_ >= 0) {
    for (int32_t i : at_bg_) {
      PixelState& s = state_[i];
      s.scene_n =
          (still_[i] & kWasFg) ? 0 : static_cast<uint8_t>(std::min(s.scene_n + 1, 255));
      Settle(i);
    }
  }
  Pass<true, true>(depth_m, mask);
  if (discovery_end_ < 0 && nearer_seeds_ > 0)
    discovery_end_ = frames_ + options_.discovery_frames;
  // The still foreground of this frame set, for the next (Extend() adds to
  // it). A still part hidden by a nearer surface, or not measured, keeps its
  // mark: it seeds itself again when it reappears (without that, a forearm
  // passing in front of the far worker's still hip erased the hip for good).
  // Only candidates can be foreground, and only flagged pixels carry a mark:
  // two sparse passes.
  // next_still_ holds marks two frame sets old, all listed in flagged_.
  for (int32_t i : flagged_) next_still_[i] = 0;
  flagged_.clear();
  at_bg_.clear();
  const float* depth = depth_m.data.data();
  for (int32_t i : last_flagged_) {
    if (depth[i] > 0.f) continue;
    next_still_[i] = still_[i];  // invalid: no evidence either way
    flagged_.push_back(i);
  }
  const uint8_t* out = mask->data.data();
  for (int32_t i : candidates_) {
    const uint8_t st = status_[i];
    uint8_t f;
    if (st == kAtBg) {
      at_bg_.push_back(i);
      f = out[i] ? kWasFg | kStillFg : 0;
    } else if (st == kNearer) {
      f = (out[i] ? kWasFg : 0) | (still_[i] & kStillFg);
    } else {
      f = out[i] ? kWasFg : 0;
    }
    next_still_[i] = f;
    if (f) flagged_.push_back(i);
  }
  pending_ = true;
  ++frames_;
}

ImageF MinimumBackground::BackgroundDepth() const {
  ImageF out(width_, height_, 1, 0.f);
  out.data = bg_m_;
  return out;
}

}  // namespace mkpose
