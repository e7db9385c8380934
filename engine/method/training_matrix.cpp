#include "engine/method/training_matrix.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <span>
#include <stdexcept>

#include "engine/core/resample.hpp"
#include "engine/io/read_recording.hpp"
#include "engine/method/body_size_reference.hpp"
#include "engine/method/evaluation.hpp"

namespace kata {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A trained pair is scored on the user's next takes of the motion (cyclically), at most
// this many: enough to see a selection that does not carry to another take, and it
// keeps the HDM05 matrix (216 pairs across people) to a few alignments per pair.
constexpr int kHeldOutTakes = 2;

std::string lower_extension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// The folder's skeleton for an AMC take: the .asf whose stem begins the take's name
// (the longest such), else the folder's only .asf; empty when there is none.
std::filesystem::path skeleton_for(const std::filesystem::path& amc,
                                   const std::vector<std::filesystem::path>& skeletons) {
  const std::string name = amc.stem().string();
  std::filesystem::path best;
  for (const auto& s : skeletons) {
    const std::string stem = s.stem().string();
    if (name.rfind(stem, 0) == 0 && stem.size() > best.stem().string().size()) best = s;
  }
  if (best.empty() && skeletons.size() == 1) best = skeletons.front();
  return best;
}

}  // namespace

const char* matrix_pair_kind_name(MatrixPairKind kind) {
  switch (kind) {
    case MatrixPairKind::kSelf: return "self";
    case MatrixPairKind::kSameMotion: return "same motion";
    case MatrixPairKind::kOtherMotion: return "other motion";
  }
  return "?";
}

std::string person_of_take(const std::string& file, const std::string& skeleton) {
  if (!skeleton.empty()) return std::filesystem::path(skeleton).stem().string();
  return std::filesystem::path(file).lexically_normal().parent_path().filename().string();
}

std::vector<MatrixTake> matrix_takes(const std::string& folder, double rate_hz, double first_s) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(folder, error)) throw std::invalid_argument(folder + ": not a folder");
  std::vector<fs::path> files, skeletons;
  for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = lower_extension(e.path());
    if (ext == ".asf") skeletons.push_back(e.path());
    if (ext == ".amc" || ext == ".c3d" || ext == ".bvh" || ext == ".trc") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::invalid_argument(folder + ": no take (.amc, .c3d, .bvh or .trc) in the folder");
  fs::path named = fs::path(folder).lexically_normal();
  if (named.filename().empty()) named = named.parent_path();  // "dir/" names dir
  const std::string motion = named.filename().string();
  std::vector<MatrixTake> takes;
  for (const fs::path& f : files) {
    ReadOptions options;
    if (lower_extension(f) == ".amc") {
      const fs::path skeleton = skeleton_for(f, skeletons);
      if (skeleton.empty()) throw std::invalid_argument(f.string() + ": no .asf skeleton in its folder for it");
      options.skeleton = skeleton.string();
    }
    const std::string person = person_of_take(f.string(), options.skeleton ? *options.skeleton : std::string());
    Recording r = resample(read_recording(f.string(), options), rate_hz);
    if (first_s > 0) {
      const auto frames = static_cast<std::size_t>(std::lround(first_s * rate_hz));
      if (frames < r.frame_count()) r = slice_frames(r, 0, frames);
    }
    takes.push_back({f.string(), motion, person, std::move(r)});
  }
  return takes;
}

MatrixSummary TrainingMatrix::summary(MatrixPairKind kind) const {
  MatrixSummary s;
  for (const MatrixPair& p : pairs) {
    if (p.kind != kind) continue;
    ++s.pairs;
    if (p.trained) {
      ++s.trained;
      if (std::isfinite(p.predictive_r2)) s.predictive_r2.push_back(p.predictive_r2);
    } else {
      ++s.refusals[refusal_name(p.refusal)];
    }
  }
  return s;
}

double held_out_r2(const Tables& tables, std::size_t motion, const Recording& actor, const Recording& take,
                   const TrainingParams& params) {
  const auto user_set = guess_group_set(take.layout()), actor_set = guess_group_set(actor.layout());
  if (!user_set || !actor_set || motion >= tables.motions.size()) return kNaN;
  DtwParams dtw = params.dtw;
  dtw.criteria.min_energy_agreement = 0;
  dtw.criteria.max_path_disagreement = std::numeric_limits<double>::infinity();
  FramePairs pairs;
  try {
    pairs = align_dtw(group_series(take, resolve_groups(*user_set, take.layout()), params.alignment_window),
                      group_series(actor, resolve_groups(*actor_set, actor.layout()), params.alignment_window), dtw);
  } catch (const std::exception&) {
    return kNaN;
  }
  const double scale = coordinate_scale(tables, body_size_mm(take, tables));
  if (!std::isfinite(scale)) return kNaN;
  Eigen::VectorXd row(static_cast<Eigen::Index>(3 * take.marker_count()));
  double sum = 0;
  int counted = 0;
  for (const PrimitiveTable& p : tables.motions[motion].primitives) {
    std::vector<double> y, predicted;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const std::size_t a = pairs.actor_frame[k];
      if (a < p.actor_start || a >= p.actor_end) continue;
      root_relative_coordinates(take.frame(pairs.user_frame[k]), tables.user_root_markers, scale,
                                std::span<double>(row.data(), static_cast<std::size_t>(row.size())));
      const double estimate = estimate_objective(p, row);
      if (!std::isfinite(estimate)) continue;
      y.push_back(p.objective[a - p.actor_start]);
      predicted.push_back(estimate);
    }
    if (y.size() < 3) continue;
    double mean = 0;
    for (double v : y) mean += v / static_cast<double>(y.size());
    double sse = 0, sst = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      sse += (y[i] - predicted[i]) * (y[i] - predicted[i]);
      sst += (y[i] - mean) * (y[i] - mean);
    }
    if (!(sst > 0)) continue;
    sum += 1 - sse / sst;
    ++counted;
  }
  return counted > 0 ? sum / counted : kNaN;
}

TrainingMatrix run_training_matrix(std::vector<MatrixTake> takes, const TrainingParams& params, bool cross_motion) {
  TrainingMatrix m;
  m.takes = std::move(takes);
  const std::size_t n = m.takes.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t u = 0; u < n; ++u) {
      const MatrixTake& actor = m.takes[a];
      const MatrixTake& user = m.takes[u];
      MatrixPair pair;
      pair.actor = a;
      pair.user = u;
      if (a == u)
        pair.kind = MatrixPairKind::kSelf;
      else if (actor.motion != user.motion)
        pair.kind = MatrixPairKind::kOtherMotion;
      else if (actor.person != user.person)
        pair.kind = MatrixPairKind::kSameMotion;
      else
        continue;  // two takes of one person: neither self nor across people
      if (pair.kind == MatrixPairKind::kOtherMotion && !cross_motion) continue;
      TrainingParams p = params;
      p.pairing = pair.kind == MatrixPairKind::kSelf ? PairingProtocol::kSync : PairingProtocol::kDtw;
      try {
        const TrainingResult r = train({TrainingMotion{actor.motion, actor.recording, {user.recording}}}, p);
        pair.trained = true;
        pair.min_r2 = 1;
        for (const PrimitiveReport& pr : r.motions.front().primitives) pair.min_r2 = std::min(pair.min_r2, pr.r2);
        pair.primitives = r.motions.front().primitives.size();
        pair.predictive_r2 = kNaN;
        if (pair.kind == MatrixPairKind::kSameMotion) {
          double sum = 0;
          int count = 0, tried = 0;
          for (std::size_t step = 1; step < n && tried < kHeldOutTakes; ++step) {
            const std::size_t o = (u + step) % n;
            const MatrixTake& other = m.takes[o];
            if (other.person != user.person || other.motion != user.motion) continue;
            ++tried;
            const double r2 = held_out_r2(r.tables, 0, actor.recording, other.recording, p);
            if (std::isfinite(r2)) {
              sum += r2;
              ++count;
            }
          }
          if (count > 0) pair.predictive_r2 = sum / count;
        }
      } catch (const TrainingError& e) {
        pair.refusal = e.reason();
        pair.message = e.what();
      }
      m.pairs.push_back(std::move(pair));
    }
  }
  return m;
}

}  // namespace kata
