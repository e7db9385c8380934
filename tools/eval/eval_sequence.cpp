#include "tools/eval/eval_sequence.hpp"

#include <cctype>
#include <filesystem>
#include <stdexcept>

#include <toml++/toml.h>

namespace kata::cli {

namespace {
[[noreturn]] void fail(const std::string& file, const std::string& where, const std::string& what) {
  throw std::invalid_argument(file + ": " + where + ": " + what);
}
}  // namespace

std::vector<SequencePlay> read_sequence(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(path + ":" + std::to_string(e.source().begin.line) + ": " +
                                std::string(e.description()));
  }
  for (const auto& [key, value] : root) {
    if (key.str() != "play") fail(path, "sequence", "unknown key '" + std::string(key.str()) + "' (known: play)");
  }
  const toml::array* plays = root["play"].as_array();
  if (plays == nullptr || plays->empty()) fail(path, "play", "no [[play]] in the sequence");
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  std::vector<SequencePlay> out;
  for (std::size_t i = 0; i < plays->size(); ++i) {
    const std::string where = "play[" + std::to_string(i) + "]";
    const toml::table* t = (*plays)[i].as_table();
    if (t == nullptr) fail(path, where, "must be a [[play]] table");
    for (const auto& [key, value] : *t) {
      const std::string k(key.str());
      if (k != "motion" && k != "file" && k != "skeleton" && k != "frames" && k != "truth" && k != "truth_rate_hz") {
        fail(path, where, "unknown key '" + k + "' (known: file, frames, motion, skeleton, truth, truth_rate_hz)");
      }
    }
    SequencePlay play;
    play.motion = (*t)["motion"].value<std::string>().value_or("");
    if (play.motion.empty()) fail(path, where + ".motion", "missing (the true motion, by its name in the tables)");
    const auto file = (*t)["file"].value<std::string>();
    if (!file || file->empty()) fail(path, where + ".file", "missing (a path relative to the sequence file)");
    play.recording.file = (folder / *file).lexically_normal().string();
    if (const toml::node* skeleton = t->get("skeleton")) {
      const auto s = skeleton->value<std::string>();
      if (!s || s->empty()) fail(path, where + ".skeleton", "must be the path of an ASF file");
      play.recording.skeleton = (folder / *s).lexically_normal().string();
      std::string extension = std::filesystem::path(*file).extension().string();
      for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (extension != ".amc")
        fail(path, where + ".skeleton", "belongs to an .amc file only (file is '" + *file + "')");
    }
    if (const toml::node* frames = t->get("frames")) {
      const toml::array* a = frames->as_array();
      if (a == nullptr || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer()) {
        fail(path, where + ".frames", "must be [first, last] frame numbers");
      }
      const auto first = (*a)[0].value<std::int64_t>().value_or(-1), last = (*a)[1].value<std::int64_t>().value_or(-1);
      if (first < 0 || last <= first) fail(path, where + ".frames", "needs 0 <= first < last");
      play.recording.frames = std::make_pair(static_cast<std::size_t>(first), static_cast<std::size_t>(last));
    }
    if (const toml::node* truth = t->get("truth")) {
      const auto s = truth->value<std::string>();
      if (!s || s->empty()) fail(path, where + ".truth", "must be the path of a truth CSV (user frame -> actor frame)");
      if (play.recording.frames)
        fail(path, where + ".truth", "cannot be combined with frames (the truth is the whole file's)");
      play.truth = (folder / *s).lexically_normal().string();
    }
    if (const toml::node* rate = t->get("truth_rate_hz")) {
      const auto hz = rate->value<double>();
      if (play.truth.empty()) fail(path, where + ".truth_rate_hz", "belongs to a truth (no truth = \"...\" given)");
      if (!hz || !(*hz >= 1.0 && *hz <= 10000.0)) fail(path, where + ".truth_rate_hz", "must be a rate in 1-10000 Hz");
      play.truth_rate_hz = *hz;
    }
    out.push_back(std::move(play));
  }
  return out;
}

}  // namespace kata::cli
