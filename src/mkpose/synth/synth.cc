#include "mkpose/synth/synth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>

#include "mkpose/io/kinect.h"
#include "mkpose/io/pcd.h"
#include "mkpose/io/pnm.h"
#include "mkpose/io/recording.h"
#include "mkpose/io/vicon.h"
#include "mkpose/synth/random.h"
#include "mkpose/util/check.h"
#include "mkpose/util/error.h"
#include "mkpose/util/interrupt.h"
#include "mkpose/util/log.h"
#include "mkpose/util/options.h"

namespace fs = std::filesystem;

namespace mkpose {

namespace {

// The projector sits 7.5 cm from the IR camera along its +x axis
// (FORMAT.md's depth_dcmos_emitter), so shadows fall left of foreground edges.
constexpr double kProjectorBaselineM = 0.075;

const NormalTable& Normals() {
  static const NormalTable t;
  return t;
}

double RoundMicro(double t) { return std::round(t * 1e6) / 1e6; }

std::vector<std::string> SubjectNames(int n) {
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back("Worker" + std::to_string(i + 1));
  return out;
}

}  // namespace

// ---------------------------------------------------------------- options

bool KinectSimOptions::Check(std::string* why) const {
  MKPOSE_CHECK_OPTION(frame_rate_hz >= 1 && frame_rate_hz <= 120, frame_rate_hz,
                      "in [1, 120] Hz");
  MKPOSE_CHECK_OPTION(jitter_ms >= 0 && jitter_ms <= 5, jitter_ms, "in [0, 5] ms");
  MKPOSE_CHECK_OPTION(max_start_offset_ms >= 0 && max_start_offset_ms <= 1000,
                      max_start_offset_ms, "in [0, 1000] ms");
  MKPOSE_CHECK_OPTION(clock_drift_ppm >= 0 && clock_drift_ppm <= 1000, clock_drift_ppm,
                      "in [0, 1000]");
  MKPOSE_CHECK_OPTION(depth_noise_raw >= 0 && depth_noise_raw <= 20, depth_noise_raw,
                      "in [0, 20] raw units");
  MKPOSE_CHECK_OPTION(edge_dropout >= 0 && edge_dropout <= 1, edge_dropout, "in [0, 1]");
  MKPOSE_CHECK_OPTION_GT(edge_jump_m, 0.0);
  MKPOSE_CHECK_OPTION(invalid_right_columns >= 0 && invalid_right_columns <= 64,
                      invalid_right_columns, "in [0, 64]");
  MKPOSE_CHECK_OPTION(color_noise >= 0 && color_noise <= 50, color_noise, "in [0, 50]");
  MKPOSE_CHECK_OPTION(device_clock_wrap_ms >= -1 && device_clock_wrap_ms <= 71000,
                      device_clock_wrap_ms, "-1 (random) or in [0, 71000] ms");
  return true;
}

void KinectSimOptions::Register(OptionRegistry* r, const std::string& prefix) {
  r->Add(prefix + ".frame_rate_hz", &frame_rate_hz,
         "frame rate of each depth and colour stream");
  r->Add(prefix + ".jitter_ms", &jitter_ms,
         "std. dev. of each frame's exposure instant (ms)");
  r->Add(prefix + ".max_start_offset_ms", &max_start_offset_ms,
         "each stream starts at a random offset up to this (ms)");
  r->Add(prefix + ".clock_drift_ppm", &clock_drift_ppm,
         "largest clock drift of a Kinect (ppm)");
  r->Add(prefix + ".depth_noise_raw", &depth_noise_raw,
         "std. dev. of the disparity noise (raw 11-bit units)");
  r->Add(prefix + ".shadows", &shadows,
         "no depth where the projector cannot see (edge shadows)");
  r->Add(prefix + ".edge_dropout", &edge_dropout,
         "probability of no depth at a depth edge");
  r->Add(prefix + ".edge_jump_m", &edge_jump_m,
         "neighbour depth difference (per metre of depth) that makes a depth edge");
  r->Add(prefix + ".invalid_right_columns", &invalid_right_columns,
         "rightmost depth columns without depth (Kinect v1: 8)");
  r->Add(prefix + ".accel_dumps", &accel_dumps,
         "write fakenect's accelerometer a-*.dump files (readers ignore them)");
  r->Add(prefix + ".color_noise", &color_noise,
         "std. dev. of the colour sensor noise (8-bit units per channel)");
  r->Add(prefix + ".device_clock_wrap_ms", &device_clock_wrap_ms,
         "-1: random 60 MHz clock starts; else every clock wraps this many ms in");
}

SynthOptions::SynthOptions() { body1.height_m = 1.68; }

bool SynthOptions::Check(std::string* why) const {
  if (FindScenario(scenario) == nullptr) {
    std::string names;
    for (const auto& s : Scenarios())
      names += std::string(names.empty() ? "" : ", ") + s.name;
    return internal::CheckFailed(why, "scenario", scenario, ("one of " + names).c_str());
  }
  MKPOSE_CHECK_OPTION(seconds > 0 && seconds <= 3600, seconds, "in (0, 3600] s");
  MKPOSE_CHECK_OPTION(depth_encoding == "raw11_pgm" || depth_encoding == "raw11_packed",
                      depth_encoding, "raw11_pgm or raw11_packed");
  MKPOSE_CHECK_OPTION(color_encoding == "bayer_grbg" || color_encoding == "rgb24",
                      color_encoding, "bayer_grbg or rgb24");
  MKPOSE_CHECK_OPTION(start_host_time > 0 && start_host_time < 4e9, start_host_time,
                      "in (0, 4e9) s");
  MKPOSE_CHECK_OPTION(vicon_rate_hz >= 1 && vicon_rate_hz <= 1000, vicon_rate_hz,
                      "in [1, 1000] Hz");
  MKPOSE_CHECK_OPTION(vicon_lead_s >= 0 && vicon_lead_s <= 10, vicon_lead_s,
                      "in [0, 10] s");
  return kinect.Check(why) && rig.Check(why) && body0.Check(why) && body1.Check(why);
}

void SynthOptions::Register(OptionRegistry* r, const std::string& prefix) {
  std::vector<std::string> names;
  for (const auto& s : Scenarios()) names.push_back(s.name);
  r->Add(prefix + ".scenario", &scenario, "the scripted motion (mkpose synth --list)",
         names);
  r->Add(prefix + ".seconds", &seconds, "length of the Kinect recording (s)");
  r->Add(prefix + ".seed", &seed, "seed of every random choice");
  r->Add(prefix + ".depth_encoding", &depth_encoding, "depth file encoding",
         {"raw11_pgm", "raw11_packed"});
  r->Add(prefix + ".color_encoding", &color_encoding, "colour file encoding",
         {"bayer_grbg", "rgb24"});
  r->Add(prefix + ".foreground_only", &foreground_only,
         "write merged foreground clouds instead of Kinect recordings");
  r->Add(prefix + ".start_host_time", &start_host_time,
         "host time of the recording start (s)");
  r->Add(prefix + ".vicon_rate_hz", &vicon_rate_hz, "Vicon sample rate (Hz)");
  r->Add(prefix + ".vicon_lead_s", &vicon_lead_s,
         "the Vicon starts this long before the Kinects");
  kinect.Register(r, prefix + ".kinect");
  rig.Register(r, prefix + ".rig");
  body0.Register(r, prefix + ".body0");
  body1.Register(r, prefix + ".body1");
  r->AddCheck([this](std::string* why) { return Check(why); });
}

std::string SynthSummary::BriefReport() const {
  char buf[512];
  std::snprintf(
      buf, sizeof(buf),
      "%s: %d frame sets (%lld depth, %lld colour, %lld label frames, %lld foreground "
      "clouds), %lld Vicon frames, %.2f s of host time, %d device clock wrap(s), "
      "%.1f MB in %.1f s, %.1f s CPU (%.1f frame sets/s, %.1f per CPU second)",
      scenario.c_str(), frame_sets, static_cast<long long>(depth_frames),
      static_cast<long long>(color_frames), static_cast<long long>(label_frames),
      static_cast<long long>(foreground_clouds), static_cast<long long>(vicon_frames),
      last_host_time - first_host_time, device_clock_wraps, bytes_written / 1e6, wall_s,
      cpu_s, wall_s > 0 ? frame_sets / wall_s : 0.0,
      cpu_s > 0 ? frame_sets / cpu_s : 0.0);
  return buf;
}

double RawFromDepthContinuous(const DepthModel& m, double depth_m) {
  // FORMAT.md's model solved for raw: a = z_cm - ref, metric = a * dcmos / (ref + a).
  const double a = depth_m * 100.0 - m.ref_dist_cm;
  const double metric = a * m.dcmos_emitter_cm / (m.ref_dist_cm + a);
  return 4.0 * (metric / m.ref_pix_size_mm + 0.375) + 4.0 * m.const_shift;
}

// ---------------------------------------------------------------- generator

struct SequenceGenerator::PerKinect {
  RenderBuffers ir_static, rgb_static, ir, rgb;
  Eigen::Isometry3d ir_from_world, rgb_from_world;
  std::vector<float> ray_x;  // undistorted x/z of each IR pixel (true intrinsics)
  std::array<bool, 2048> raw_valid;
  std::vector<StreamFrame> depth_frames, color_frames;
  bool wrapped = false;
  std::unique_ptr<DepthProjector> projector;  // written calibration, for RenderForeground
  std::unique_ptr<DepthLut> written_lut;
};

SequenceGenerator::SequenceGenerator(const SynthOptions& options) : options_(options) {
  std::string why;
  if (!options_.Check(&why)) throw OptionError("synth: " + why);
  const uint64_t seed = static_cast<uint64_t>(options_.seed);
  scenario_ = std::make_unique<Scenario>(
      options_.scenario, std::vector<BodyOptions>{options_.body0, options_.body1}, seed);
  rig_ = BuildRig(options_.rig, seed);
  if (options_.kinect.color_noise > 0) {
    color_noise_.resize(1 << 16);
    for (int i = 0; i < (1 << 16); ++i)
      color_noise_[i] = static_cast<int16_t>(std::lround(
          options_.kinect.color_noise * Normals().From16(static_cast<uint64_t>(i))));
  }
  scene_mesh_ = BuildSceneMesh(SceneLayout());
  const KinectSimOptions& ko = options_.kinect;
  for (int k = 0; k < num_kinects(); ++k) {
    auto pk = std::make_unique<PerKinect>();
    const KinectCalibration& c = rig_[k].truth;
    pk->ir_from_world = c.rgb_from_ir.inverse() * c.rgb_from_world;
    pk->rgb_from_world = c.rgb_from_world;
    pk->ir_static.Reset(c.ir.width, c.ir.height, false);
    Rasterize(scene_mesh_, c.ir, pk->ir_from_world, false, &pk->ir_static);
    pk->rgb_static.Reset(c.rgb.width, c.rgb.height, true);
    Rasterize(scene_mesh_, c.rgb, pk->rgb_from_world, true, &pk->rgb_static);
    const UndistortTable rays(c.ir);
    pk->ray_x.resize(static_cast<size_t>(c.ir.width) * c.ir.height);
    for (int v = 0; v < c.ir.height; ++v)
      for (int u = 0; u < c.ir.width; ++u)
        pk->ray_x[v * c.ir.width + u] = rays.ray(u, v).x();
    const DepthLut lut(c.depth);
    for (int r = 0; r < 2048; ++r) pk->raw_valid[r] = lut(static_cast<uint16_t>(r)) > 0;

    // Stream timing: free-running 30 Hz streams with their own offsets and
    // jitter, one 60 MHz device clock per Kinect starting anywhere in uint32.
    Rng rng(HashCombine(seed, 0x71AE + k));
    uint32_t dev0 = static_cast<uint32_t>(rng.Next() >> 32);
    if (ko.device_clock_wrap_ms >= 0)
      dev0 = static_cast<uint32_t>(4294967296.0 - ko.device_clock_wrap_ms * 60000.0);
    const double drift = rng.Uniform(-1, 1) * ko.clock_drift_ppm * 1e-6;
    double last_tau = 0;
    for (int stream = 0; stream < 2; ++stream) {
      std::vector<StreamFrame>& frames =
          stream == 0 ? pk->depth_frames : pk->color_frames;
      const double offset = rng.Uniform(0, ko.max_start_offset_ms * 1e-3);
      for (int i = 0;; ++i) {
        const double jitter =
            std::clamp(rng.Normal(), -3.0, 3.0) * ko.jitter_ms * 1e-3;  // device seconds
        const double tau = offset + i / ko.frame_rate_hz + jitter;
        const double host = RoundMicro(options_.start_host_time + tau * (1 + drift));
        if (host - options_.start_host_time >= options_.seconds) break;
        StreamFrame f;
        f.host_time = host;
        const double ticks = std::round(tau * 60e6);
        f.dev_ts = static_cast<uint32_t>(dev0 + static_cast<uint64_t>(ticks));
        frames.push_back(f);
        last_tau = std::max(last_tau, tau);
      }
    }
    pk->wrapped = static_cast<uint64_t>(dev0) + static_cast<uint64_t>(last_tau * 60e6) >
                  0xFFFFFFFFull;
    pk->ir = pk->ir_static;
    pk->rgb = pk->rgb_static;
    kinects_.push_back(std::move(pk));
  }
}

SequenceGenerator::~SequenceGenerator() = default;

SequenceInfo SequenceGenerator::Info() const {
  SequenceInfo info;
  info.name = options_.scenario;
  // Foreground-only too: datasets/FORMAT.md, `kinects` is the views the clouds name.
  info.kinects = num_kinects();
  info.subjects = SubjectNames(scenario_->num_subjects());
  info.depth_encoding = options_.depth_encoding == "raw11_packed"
                            ? DepthEncoding::kRaw11Packed
                            : DepthEncoding::kRaw11Pgm;
  info.color_encoding = options_.color_encoding == "rgb24" ? ColorEncoding::kRgb24
                                                           : ColorEncoding::kBayerGrbg;
  info.depth_width = rig_[0].truth.ir.width;
  info.depth_height = rig_[0].truth.ir.height;
  info.color_width = rig_[0].truth.rgb.width;
  info.color_height = rig_[0].truth.rgb.height;
  info.synthetic = true;
  info.foreground_only = options_.foreground_only;
  return info;
}

ViconCalibration SequenceGenerator::Vicon() const {
  ViconCalibration v;
  v.world_from_vicon = Eigen::Isometry3d::Identity();
  v.rate_hz = options_.vicon_rate_hz;
  v.first_frame_host_time = RoundMicro(options_.start_host_time - options_.vicon_lead_s);
  return v;
}

const std::vector<StreamFrame>& SequenceGenerator::Frames(int k, bool color) const {
  return color ? kinects_[k]->color_frames : kinects_[k]->depth_frames;
}

SurfaceMesh SequenceGenerator::MeshAt(double host_time) const {
  SurfaceMesh m = scene_mesh_;
  scenario_->AppendMesh(ScenarioTime(host_time), &m);
  return m;
}

void SequenceGenerator::RenderDepth(int k, double host_time, uint64_t frame_key,
                                    ImageU16* raw, ImageU8* labels,
                                    ImageF* true_depth_m) {
  PerKinect& pk = *kinects_[k];
  const KinectCalibration& c = rig_[k].truth;
  const KinectSimOptions& ko = options_.kinect;
  const int W = c.ir.width, H = c.ir.height;
  pk.ir.z = pk.ir_static.z;
  pk.ir.label = pk.ir_static.label;
  body_mesh_.Clear();
  scenario_->AppendMesh(ScenarioTime(host_time), &body_mesh_);
  Rasterize(body_mesh_, c.ir, pk.ir_from_world, false, &pk.ir);
  const std::vector<float>& z = pk.ir.z;

  *raw = ImageU16(W, H, 1, kRawDepthInvalid);
  *labels = ImageU8(W, H, 1, 0);
  std::copy(pk.ir.label.begin(), pk.ir.label.end(), labels->data.begin());
  if (true_depth_m != nullptr) {
    *true_depth_m = ImageF(W, H, 1, 0.0f);
    for (size_t i = 0; i < z.size(); ++i)
      true_depth_m->data[i] = std::isfinite(z[i]) ? z[i] : 0.0f;
  }
  const uint64_t key =
      HashCombine(HashCombine(static_cast<uint64_t>(options_.seed), 0xD3 + k), frame_key);
  const NormalTable& normal = Normals();
  const float b = static_cast<float>(kProjectorBaselineM);
  const int valid_w = W - ko.invalid_right_columns;
  const uint64_t dropout_threshold =
      static_cast<uint64_t>(ko.edge_dropout * 18446744073709551615.0);
  std::vector<uint8_t> lit(W);
  for (int v = 0; v < H; ++v) {
    const float* zr = &z[static_cast<size_t>(v) * W];
    // Shadows: scanning right to left, a point is lit only if its projector
    // coordinate x/z - b/z is below every one seen to its right (a nearer
    // surface to the right hides it from the projector).
    std::fill(lit.begin(), lit.end(), 1);
    if (ko.shadows) {
      float min_xp = std::numeric_limits<float>::infinity();
      const float* rx = &pk.ray_x[static_cast<size_t>(v) * W];
      for (int u = W - 1; u >= 0; --u) {
        if (!std::isfinite(zr[u])) continue;
        const float xp = rx[u] - b / zr[u];
        if (xp > min_xp + 1e-5f)
          lit[u] = 0;
        else
          min_xp = std::min(min_xp, xp);
      }
    }
    uint16_t* out = raw->row(v);
    for (int u = 0; u < valid_w; ++u) {
      const float d = zr[u];
      if (!std::isfinite(d) || !lit[u]) continue;
      const uint64_t h = HashCombine(key, static_cast<uint64_t>(v) * W + u);
      // Mixed pixels at depth edges: the correlation window straddles two
      // surfaces and the Kinect returns nothing.
      if (ko.edge_dropout > 0) {
        const float jump = static_cast<float>(ko.edge_jump_m) * d;
        bool edge = false;
        if (u > 0 && !(std::abs(zr[u - 1] - d) <= jump)) edge = true;
        if (u + 1 < W && !(std::abs(zr[u + 1] - d) <= jump)) edge = true;
        if (v > 0 && !(std::abs(zr[u - W] - d) <= jump)) edge = true;
        if (v + 1 < H && !(std::abs(zr[u + W] - d) <= jump)) edge = true;
        if (edge && SplitMix64(h) < dropout_threshold) continue;
      }
      const double r =
          RawFromDepthContinuous(c.depth, d) + ko.depth_noise_raw * normal(h);
      const long ri = std::lround(r);
      if (ri < 0 || ri >= kRawDepthInvalid || !pk.raw_valid[ri]) continue;
      out[u] = static_cast<uint16_t>(ri);
    }
  }
}

void SequenceGenerator::RenderColor(int k, double host_time, ImageU8* rgb) {
  PerKinect& pk = *kinects_[k];
  const KinectCalibration& c = rig_[k].truth;
  pk.rgb.z = pk.rgb_static.z;
  pk.rgb.label = pk.rgb_static.label;
  pk.rgb.rgb = pk.rgb_static.rgb;
  body_mesh_.Clear();
  scenario_->AppendMesh(ScenarioTime(host_time), &body_mesh_);
  Rasterize(body_mesh_, c.rgb, pk.rgb_from_world, true, &pk.rgb);
  rgb->width = c.rgb.width;
  rgb->height = c.rgb.height;
  rgb->channels = 3;
  rgb->data = pk.rgb.rgb;
  // Sensor noise, keyed by the Kinect and the exposure instant (us): one
  // hash per pixel, three 16-bit draws from a table of rounded noise values.
  if (!color_noise_.empty()) {
    const uint64_t key =
        HashCombine(HashCombine(static_cast<uint64_t>(options_.seed), 0xC0 + k),
                    static_cast<uint64_t>(std::llround(host_time * 1e6)));
    uint8_t* p = rgb->data.data();
    const size_t n = rgb->data.size() / 3;
    for (size_t i = 0; i < n; ++i, p += 3) {
      const uint64_t h = SplitMix64(key + i);
      for (int ch = 0; ch < 3; ++ch) {
        const int v = p[ch] + color_noise_[(h >> (16 * ch)) & 0xFFFF];
        p[ch] = static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
      }
    }
  }
}

int SequenceGenerator::NumForegroundSets() const {
  int sets = std::numeric_limits<int>::max();
  for (int k = 0; k < num_kinects(); ++k)
    sets = std::min(sets, static_cast<int>(Frames(k, false).size()));
  return sets;
}

double SequenceGenerator::RenderForeground(int set, ForegroundCloud* cloud,
                                           std::vector<uint8_t>* labels_out) {
  // Issue 9: the merged foreground of a frame set, from the same rendered
  // frames as the raw sequence (noise, shadows and holes included),
  // back-projected with the written calibration as the recording system did.
  cloud->xyz.clear();
  cloud->rgb.clear();
  cloud->view.clear();
  cloud->dropped_points = 0;
  if (labels_out != nullptr) labels_out->clear();
  double t_sum = 0;
  ImageU16 raw;
  ImageU8 labels, rgb;
  for (int k = 0; k < num_kinects(); ++k) {
    PerKinect& pk = *kinects_[k];
    const KinectCalibration& wc = rig_[k].written;
    if (!pk.projector) {
      pk.projector = std::make_unique<DepthProjector>(wc);
      pk.written_lut = std::make_unique<DepthLut>(wc.depth);
    }
    const StreamFrame& d = pk.depth_frames.at(set);
    t_sum += d.host_time;
    RenderDepth(k, d.host_time, static_cast<uint64_t>(set), &raw, &labels);
    // The colour frame nearest in time gives the points their colour.
    const auto& cf = pk.color_frames;
    size_t best = 0;
    for (size_t j = 1; j < cf.size(); ++j)
      if (std::abs(cf[j].host_time - d.host_time) <
          std::abs(cf[best].host_time - d.host_time))
        best = j;
    if (!cf.empty()) RenderColor(k, cf[best].host_time, &rgb);
    const ImageF depth = DecodeDepth(raw, *pk.written_lut);
    for (int v = 0; v < depth.height; ++v)
      for (int u = 0; u < depth.width; ++u) {
        const float z = depth.at(u, v);
        if (!(z > 0) || labels.at(u, v) == 0) continue;
        const Eigen::Vector3f p = pk.projector->WorldPoint(u, v, z);
        uint32_t packed_rgb = 0;
        if (!cf.empty()) {
          const Eigen::Vector2d px = ProjectToRgb(wc, p.cast<double>());
          if (std::isfinite(px.x()) && std::isfinite(px.y())) {
            const int pu = static_cast<int>(std::lround(px.x()));
            const int pv = static_cast<int>(std::lround(px.y()));
            if (pu >= 0 && pv >= 0 && pu < rgb.width && pv < rgb.height)
              packed_rgb = (static_cast<uint32_t>(rgb.at(pu, pv, 0)) << 16) |
                           (static_cast<uint32_t>(rgb.at(pu, pv, 1)) << 8) |
                           rgb.at(pu, pv, 2);
          }
        }
        cloud->xyz.push_back(p);
        cloud->rgb.push_back(packed_rgb);
        cloud->view.push_back(static_cast<uint8_t>(k));
        if (labels_out != nullptr) labels_out->push_back(labels.at(u, v));
      }
  }
  return RoundMicro(t_sum / num_kinects());
}

// ---------------------------------------------------------------- writing

namespace {

bool IsDirEmpty(const fs::path& dir) {
  return fs::is_directory(dir) && fs::directory_iterator(dir) == fs::directory_iterator();
}

// A previous output of this generator: sequence.yml says synthetic and the
// generator's own record is there.
bool IsSynthOutput(const fs::path& dir) {
  if (!fs::exists(dir / "sequence.yml") || !fs::exists(dir / "truth" / "synth.yml"))
    return false;
  try {
    return ReadSequenceInfo(dir / "sequence.yml").synthetic;
  } catch (const InputError&) {
    return false;
  }
}

struct IndexEntry {
  double host_time;
  int order;  // depth before colour at equal times
  std::string name;
};

void WriteIndex(const fs::path& file, std::vector<IndexEntry> entries) {
  std::stable_sort(
      entries.begin(), entries.end(), [](const IndexEntry& a, const IndexEntry& b) {
        return a.host_time != b.host_time ? a.host_time < b.host_time : a.order < b.order;
      });
  std::ofstream f(file, std::ios::binary);
  for (const auto& e : entries) f << e.name << '\n';
  f.close();
  if (!f) throw InputError(file, "write failed (disk full?)");
}

// freenect_raw_tilt_state as fakenect dumps it (12 bytes, little-endian):
// int16 accelerometer x, y, z (819 counts per g), int8 tilt angle (half
// degrees), a padding byte, int32 tilt status (0: stopped).
void WriteAccelDump(const fs::path& file, const KinectCalibration& c) {
  // Gravity in the IR camera frame (y down): the accelerometer's reading.
  const Eigen::Vector3d g =
      c.world_from_ir().linear().transpose() * Eigen::Vector3d(0, 0, -1);
  const int16_t ax = static_cast<int16_t>(std::lround(819 * g.x()));
  const int16_t ay = static_cast<int16_t>(std::lround(819 * g.y()));
  const int16_t az = static_cast<int16_t>(std::lround(819 * g.z()));
  const int8_t tilt = static_cast<int8_t>(std::lround(
      2 * std::asin(std::clamp(-g.z(), -1.0, 1.0)) * 180 / 3.14159265358979323846));
  uint8_t b[12] = {static_cast<uint8_t>(ax & 0xFF),
                   static_cast<uint8_t>((ax >> 8) & 0xFF),
                   static_cast<uint8_t>(ay & 0xFF),
                   static_cast<uint8_t>((ay >> 8) & 0xFF),
                   static_cast<uint8_t>(az & 0xFF),
                   static_cast<uint8_t>((az >> 8) & 0xFF),
                   static_cast<uint8_t>(tilt),
                   0,
                   0,
                   0,
                   0,
                   0};
  std::ofstream f(file, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b), sizeof(b));
  f.close();
  if (!f) throw InputError(file, "write failed (disk full?)");
}

int64_t DirectoryBytes(const fs::path& dir) {
  int64_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) total += static_cast<int64_t>(e.file_size());
  return total;
}

}  // namespace

SynthSummary WriteSequence(const SynthOptions& options, const fs::path& out_arg) {
  // "dir/" names dir: strip the trailing separator so DIR.partial is a sibling.
  fs::path out = out_arg.lexically_normal();
  if (out.filename().empty()) out = out.parent_path();
  const auto wall_start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  SynthSummary summary;
  summary.scenario = options.scenario;
  summary.out = out;
  SequenceGenerator gen(options);  // checks the options
  if (out.empty()) throw InputError(out, "no output folder given");
  if (fs::exists(out) && !fs::is_directory(out))
    throw InputError(out, "exists and is not a folder");
  if (fs::exists(out) && !IsDirEmpty(out) && !IsSynthOutput(out))
    throw InputError(
        out, "exists, is not empty and is not a synthetic sequence: not overwritten");
  fs::path partial = out;
  partial += ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  fs::create_directories(partial / "calibration", ec);
  if (ec) throw InputError(partial, "cannot be created: " + ec.message());
  // On any error the half-written folder goes (after the rename it is gone anyway).
  struct RemoveOnExit {
    fs::path dir;
    ~RemoveOnExit() {
      std::error_code e;
      fs::remove_all(dir, e);
    }
  } cleanup{partial};

  const SequenceInfo info = gen.Info();
  const ViconCalibration vicon = gen.Vicon();
  const Scenario& scenario = gen.scenario();
  const int K = gen.num_kinects();
  summary.start_host_time = options.start_host_time;
  summary.first_host_time = std::numeric_limits<double>::infinity();
  summary.last_host_time = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < K; ++k) {
    for (bool color : {false, true}) {
      const auto& fr = gen.Frames(k, color);
      if (fr.empty()) continue;
      summary.first_host_time = std::min(summary.first_host_time, fr.front().host_time);
      summary.last_host_time = std::max(summary.last_host_time, fr.back().host_time);
    }
    summary.frame_sets =
        std::max(summary.frame_sets, static_cast<int>(gen.Frames(k, false).size()));
    const auto& d = gen.Frames(k, false);
    const auto& c = gen.Frames(k, true);
    // A wrap shows as a decreasing device timestamp.
    bool wrapped = false;
    for (const auto* fr : {&d, &c})
      for (size_t i = 1; i < fr->size(); ++i)
        if ((*fr)[i].dev_ts < (*fr)[i - 1].dev_ts) wrapped = true;
    summary.device_clock_wraps += wrapped ? 1 : 0;
  }

  WriteViconCalibration(partial / "calibration" / "vicon.yml", vicon);
  fs::create_directories(partial / "truth", ec);
  fs::create_directories(partial / "vicon", ec);
  const bool packed = info.depth_encoding == DepthEncoding::kRaw11Packed;
  const bool bayer = info.color_encoding == ColorEncoding::kBayerGrbg;
  ImageU16 raw;
  ImageU8 labels, rgb;

  if (!options.foreground_only) {
    for (int k = 0; k < K; ++k) {
      WriteKinectCalibration(
          partial / "calibration" / ("kinect" + std::to_string(k) + ".yml"),
          gen.written_calibration(k));
      fs::create_directories(partial / ("kinect" + std::to_string(k)), ec);
      fs::create_directories(partial / "truth" / ("kinect" + std::to_string(k)), ec);
      if (ec) throw InputError(partial, "cannot create folders: " + ec.message());
    }
    std::vector<std::vector<IndexEntry>> index(K);
    int max_frames = 0;
    for (int k = 0; k < K; ++k)
      max_frames = std::max({max_frames, static_cast<int>(gen.Frames(k, false).size()),
                             static_cast<int>(gen.Frames(k, true).size())});
    Progress progress("synth " + options.scenario, max_frames);
    for (int i = 0; i < max_frames; ++i) {
      ThrowIfInterrupted();
      for (int k = 0; k < K; ++k) {
        const fs::path dir = partial / ("kinect" + std::to_string(k));
        const auto& d = gen.Frames(k, false);
        if (i < static_cast<int>(d.size())) {
          gen.RenderDepth(k, d[i].host_time, static_cast<uint64_t>(i), &raw, &labels);
          const std::string name = FormatFrameFileName('d', d[i].host_time, d[i].dev_ts,
                                                       packed ? "raw" : "pgm");
          if (packed)
            WriteRawDepthPacked(dir / name, raw);
          else
            WriteRawDepthPgm(dir / name, raw);
          index[k].push_back({d[i].host_time, 0, name});
          if (options.kinect.accel_dumps) {
            // fakenect records the tilt state after each frame, with device
            // timestamp 0: readers ignore this kind (FORMAT.md).
            const double t_a = d[i].host_time + 0.001;
            const std::string a_name = FormatFrameFileName('a', t_a, 0, "dump");
            WriteAccelDump(dir / a_name, gen.true_calibration(k));
            index[k].push_back({t_a, 2, a_name});
          }
          WritePgm8(partial / "truth" / ("kinect" + std::to_string(k)) /
                        FormatFrameFileName('l', d[i].host_time, d[i].dev_ts, "pgm"),
                    labels);
          ++summary.depth_frames;
          ++summary.label_frames;
        }
        const auto& c = gen.Frames(k, true);
        if (i < static_cast<int>(c.size())) {
          gen.RenderColor(k, c[i].host_time, &rgb);
          const std::string name = FormatFrameFileName(
              bayer ? 'b' : 'r', c[i].host_time, c[i].dev_ts, bayer ? "pgm" : "ppm");
          if (bayer)
            WritePgm8(dir / name, MosaicGrbg(rgb));
          else
            WritePpm(dir / name, rgb);
          index[k].push_back({c[i].host_time, 1, name});
          ++summary.color_frames;
        }
      }
      progress.Update(i + 1);
    }
    progress.Finish();
    for (int k = 0; k < K; ++k)
      WriteIndex(partial / ("kinect" + std::to_string(k)) / "INDEX.txt", index[k]);
  } else {
    // Issue 9: the merged foreground of each frame set, from the same
    // rendered frames (noise, shadows and holes included), back-projected
    // with the written calibration as the paper's recording system did.
    fs::create_directories(partial / "foreground", ec);
    int sets = gen.NumForegroundSets();
    summary.frame_sets = sets;
    Progress progress("synth " + options.scenario + " (foreground)", sets);
    ForegroundCloud cloud;
    for (int i = 0; i < sets; ++i) {
      const double t_set = gen.RenderForeground(i, &cloud);
      summary.depth_frames += K;
      WriteForegroundPcd(partial / "foreground" / FormatForegroundFileName(t_set), cloud);
      ++summary.foreground_clouds;
      summary.foreground_points += static_cast<int64_t>(cloud.xyz.size());
      progress.Update(i + 1);
    }
    progress.Finish();
  }

  // Vicon markers on the skin (vicon/skeleton.csv) and the true joint
  // centres (truth/joints.csv), same frames and timing.
  {
    const std::vector<std::string> subjects = SubjectNames(scenario.num_subjects());
    SkeletonWriter markers(partial / "vicon" / "skeleton.csv", subjects, vicon);
    SkeletonWriter joints(partial / "truth" / "joints.csv", subjects, vicon);
    const double end = options.start_host_time + options.seconds + options.vicon_lead_s;
    const int n = static_cast<int>(
                      std::floor((end - vicon.first_frame_host_time) * vicon.rate_hz)) +
                  1;
    SkeletonSample m, j;
    m.position.resize(subjects.size());
    m.visible.resize(subjects.size());
    for (auto& v : m.visible) v.fill(true);
    j = m;
    for (int f = 0; f < n; ++f) {
      const double host = vicon.first_frame_host_time + f / vicon.rate_hz;
      const double t = host - options.start_host_time;
      m.host_time = j.host_time = host;
      for (int s = 0; s < scenario.num_subjects(); ++s) {
        const BodyFrames frames = scenario.Frames(s, t);
        m.position[s] = scenario.body(s).Markers(frames);
        j.position[s] = scenario.body(s).Joints(frames);
      }
      markers.Add(m);
      joints.Add(j);
      ++summary.vicon_frames;
    }
    markers.Close();
    joints.Close();
  }

  // The generator's effective options, then sequence.yml: the last file.
  {
    SynthOptions copy = options;
    OptionRegistry registry;
    copy.Register(&registry, "synth");
    std::ofstream f(partial / "truth" / "synth.yml", std::ios::binary);
    f << "%YAML:1.0\n---\n" << registry.ToYaml();
    f.close();
    if (!f) throw InputError(partial / "truth" / "synth.yml", "write failed");
  }
  WriteSequenceInfo(partial / "sequence.yml", info);
  summary.bytes_written = DirectoryBytes(partial);
  if (fs::exists(out)) fs::remove_all(out);
  fs::rename(partial, out, ec);
  if (ec)
    throw InputError(out,
                     "cannot rename " + partial.string() + " to it: " + ec.message());
  summary.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start)
          .count();
  summary.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  summary.message = "written";
  return summary;
}

}  // namespace mkpose
