#include "tools/bench_results/ExternalBenchOutput.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

namespace qrecover::bench {
namespace {

double nsPerUnit(const std::string& unit, const std::string& where) {
  if (unit == "ns") {
    return 1.0;
  }
  if (unit == "us") {
    return 1e3;
  }
  if (unit == "ms") {
    return 1e6;
  }
  if (unit == "s") {
    return 1e9;
  }
  throw ExternalOutputError(where + ": time_unit '" + unit + "' is not ns, us, ms or s");
}

/// "17.994us" -> 17.994; throws unless the number ends in "us".
double microseconds(const std::string& token, const std::string& where) {
  if (token.size() < 3 || token.compare(token.size() - 2, 2, "us") != 0) {
    throw ExternalOutputError(where + ": '" + token + "' is not a time in us");
  }
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(token.substr(0, token.size() - 2), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != token.size() - 2 || !(value >= 0.0)) {
    throw ExternalOutputError(where + ": '" + token + "' is not a time in us");
  }
  return value;
}

}  // namespace

std::vector<GbenchFigure> parseGbenchJson(const std::string& json, const std::string& source) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(json);
  } catch (const nlohmann::json::parse_error& error) {
    throw ExternalOutputError(source + ": not JSON: " + error.what());
  }
  if (!doc.is_object() || !doc.contains("benchmarks") || !doc["benchmarks"].is_array()) {
    throw ExternalOutputError(source + ": no \"benchmarks\" array (not Google Benchmark JSON)");
  }
  std::vector<GbenchFigure> figures;
  std::size_t index = 0;
  for (const nlohmann::json& row : doc["benchmarks"]) {
    const std::string where = source + ": benchmarks[" + std::to_string(index++) + "]";
    if (!row.is_object()) {
      throw ExternalOutputError(where + ": not an object");
    }
    if (row.contains("error_occurred") && row["error_occurred"].is_boolean() &&
        row["error_occurred"].get<bool>()) {
      throw ExternalOutputError(where + ": the benchmark failed: " +
                                row.value("error_message", std::string("(no message)")));
    }
    const std::string run_type = row.value("run_type", std::string("iteration"));
    std::string name;
    if (run_type == "aggregate") {
      if (row.value("aggregate_name", std::string()) != "median") {
        continue;
      }
      name = row.value("run_name", std::string());
    } else if (run_type == "iteration") {
      name = row.value("name", std::string());
    } else {
      throw ExternalOutputError(where + ": run_type '" + run_type + "' unknown");
    }
    for (const char* key : {"real_time", "cpu_time", "iterations", "time_unit"}) {
      if (!row.contains(key)) {
        throw ExternalOutputError(where + ": key \"" + key + "\" missing");
      }
    }
    if (name.empty() || !row["real_time"].is_number() || !row["cpu_time"].is_number() ||
        !row["iterations"].is_number_integer() || !row["time_unit"].is_string()) {
      throw ExternalOutputError(where +
                                ": name, real_time, cpu_time, iterations or time_unit "
                                "of the wrong type");
    }
    const double scale = nsPerUnit(row["time_unit"].get<std::string>(), where);
    GbenchFigure figure{name, row["real_time"].get<double>() * scale,
                        row["cpu_time"].get<double>() * scale,
                        row["iterations"].get<std::int64_t>()};
    if (!(figure.real_ns >= 0.0) || !(figure.cpu_ns >= 0.0) || figure.iterations <= 0) {
      throw ExternalOutputError(where + ": negative time or no iterations");
    }
    // Repetitions: one figure per benchmark, the median aggregate replacing the single runs.
    const auto same = std::find_if(figures.begin(), figures.end(),
                                   [&](const GbenchFigure& f) { return f.name == name; });
    if (same == figures.end()) {
      figures.push_back(figure);
    } else if (run_type == "aggregate") {
      *same = figure;
    }
  }
  if (figures.empty()) {
    throw ExternalOutputError(source + ": no benchmark in \"benchmarks\"");
  }
  return figures;
}

DdsperfLatency parseDdsperfPing(const std::string& output, const std::string& source) {
  DdsperfLatency result;
  std::vector<double> medians;
  double weighted_mean = 0.0;
  std::istringstream lines(output);
  std::string line;
  std::size_t number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (line.find(" mean ") == std::string::npos || line.find(" cnt ") == std::string::npos) {
      continue;  // participants, rss and CPU lines
    }
    const std::string where = source + ":" + std::to_string(number);
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string word; words >> word;) {
      tokens.push_back(word);
    }
    auto after = [&](const std::string& key) -> const std::string& {
      const auto it = std::find(tokens.begin(), tokens.end(), key);
      if (it == tokens.end() || it + 1 == tokens.end()) {
        throw ExternalOutputError(where + ": '" + key + "' and its value missing");
      }
      return *(it + 1);
    };
    const double mean = microseconds(after("mean"), where);
    const double min = microseconds(after("min"), where);
    const double median = microseconds(after("50%"), where);
    const double p99 = microseconds(after("99%"), where);
    const double max = microseconds(after("max"), where);
    std::uint64_t count = 0;
    std::uint32_t size = 0;
    try {
      count = std::stoull(after("cnt"));
      size = static_cast<std::uint32_t>(std::stoul(after("size")));
    } catch (const std::logic_error&) {
      throw ExternalOutputError(where + ": cnt or size is not a whole number");
    }
    result.min_us = result.seconds == 0 ? min : std::min(result.min_us, min);
    result.p99_us = std::max(result.p99_us, p99);
    result.max_us = std::max(result.max_us, max);
    result.count += count;
    result.size_bytes = size;
    weighted_mean += mean * static_cast<double>(count);
    medians.push_back(median);
    ++result.seconds;
  }
  if (result.seconds == 0 || result.count == 0) {
    throw ExternalOutputError(source + ": no ddsperf latency line (did a pong answer?)");
  }
  std::sort(medians.begin(), medians.end());
  result.median_us = medians[(medians.size() - 1) / 2];
  result.mean_us = weighted_mean / static_cast<double>(result.count);
  return result;
}

}  // namespace qrecover::bench
