#include "run_progress.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace handrig::rig_run {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s{line};
  std::string cell;
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  return cells;
}

bool shown = false;

}  // namespace

RunProgress::RunProgress(std::filesystem::path run_directory) : dir_(std::move(run_directory)) {}

const ProgressState& RunProgress::poll() {
  read_events();
  read_signals();
  return state_;
}

void RunProgress::read_events() {
  std::ifstream in{dir_ / "events.jsonl", std::ios::binary};
  if (!in) return;
  in.seekg(static_cast<std::streamoff>(events_offset_));
  std::string line;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // a line still being written: read it next time
    events_offset_ += line.size() + 1;
    const nlohmann::json e = nlohmann::json::parse(line, nullptr, false);
    if (!e.is_object() || e.value("source", "") != "controller") continue;
    const std::string text = e.value("text", "");
    if (e.value("kind", "") == "state_change") {
      const std::size_t arrow = text.find(" -> ");
      if (arrow != std::string::npos) state_.phase = text.substr(arrow + 4);
    } else if (e.value("kind", "") == "fault") {
      state_.phase = text;
    }
  }
}

void RunProgress::read_signals() {
  std::ifstream in{dir_ / "signals.csv", std::ios::binary};
  if (!in) return;
  if (desired_.empty()) {
    std::string header;
    if (!std::getline(in, header) || in.eof()) return;
    const std::vector<std::string> names = split_csv(header);
    auto column = [&names](const std::string& name) {
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i] == name) return i;
      }
      return names.size();
    };
    time_column_ = column("time_s");
    cycle_column_ = column("cycle");
    for (int f = 1; f <= 3; ++f) {
      for (const char* axis : {"x", "y", "z"}) {
        desired_.push_back(column("finger" + std::to_string(f) + "_force_desired_" + axis + "_n"));
        measured_.push_back(column("finger" + std::to_string(f) + "_force_" + axis + "_n"));
      }
    }
  }
  // The last whole line: the writer appends whole lines only, but one may be half-copied here.
  in.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff start = size > 8192 ? size - 8192 : 0;
  in.seekg(start);
  std::string tail(static_cast<std::size_t>(size - start), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  const std::size_t end = tail.rfind('\n');
  if (end == std::string::npos || end == 0) return;
  const std::size_t begin = tail.rfind('\n', end - 1);
  if (begin == std::string::npos) return;
  const std::vector<std::string> cells = split_csv(tail.substr(begin + 1, end - begin - 1));
  auto value = [&cells](std::size_t i) { return i < cells.size() ? std::strtod(cells[i].c_str(), nullptr) : std::nan(""); };
  if (cells.empty() || cells[0] == "time_s") return;
  state_.time_s = value(time_column_);
  state_.cycles = static_cast<std::uint64_t>(value(cycle_column_)) + 1;
  double worst = std::nan("");
  for (std::size_t f = 0; f < 3; ++f) {
    double sq = 0.0;
    for (std::size_t a = 0; a < 3; ++a) {
      const double d = value(desired_[3 * f + a]) - value(measured_[3 * f + a]);
      sq += d * d;
    }
    if (!std::isnan(sq) && !(std::sqrt(sq) <= worst)) worst = std::sqrt(sq);
  }
  state_.force_error_n = worst;
}

void show_progress(std::FILE* terminal, const std::string& experiment, const ProgressState& s) {
  std::fprintf(terminal, "\r\033[K%s: %s  t %.2f s  cycle %llu  force error %.3f N", experiment.c_str(),
               s.phase.c_str(), s.time_s, static_cast<unsigned long long>(s.cycles), s.force_error_n);
  std::fflush(terminal);
  shown = true;
}

void end_progress(std::FILE* terminal) {
  if (!shown) return;
  std::fputc('\n', terminal);
  std::fflush(terminal);
  shown = false;
}

}  // namespace handrig::rig_run
