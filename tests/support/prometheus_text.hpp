// A strict reader of the Prometheus text exposition format (version 0.0.4) for the tests of
// /metrics: every line a # HELP, a # TYPE before its family's samples, or a sample
// name{label="value",...} value; anything else is a failure.
#pragma once

#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

namespace afsd::test {

struct PrometheusText {
  std::map<std::string, std::string> types;  // family name -> counter, gauge, ...
  std::map<std::string, double> samples;     // "name{labels}" as written (or "name") -> value
};

inline PrometheusText parse_prometheus(const std::string& text) {
  static const std::regex help(R"(# HELP ([a-zA-Z_:][a-zA-Z0-9_:]*) .*)");
  static const std::regex type(R"(# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|histogram|summary|untyped))");
  static const std::regex sample(
      R"(([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="(\\.|[^"\\])*",?)*\})? ([-+]?([0-9.eE+-]+|Inf|NaN))( [0-9]+)?)");
  PrometheusText out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::smatch m;
    if (line.empty() || std::regex_match(line, help)) continue;
    if (std::regex_match(line, m, type)) {
      if (!out.types.emplace(m[1], m[2]).second)
        throw std::runtime_error("line " + std::to_string(number) + ": second TYPE of " + m[1].str());
      continue;
    }
    if (!std::regex_match(line, m, sample))
      throw std::runtime_error("line " + std::to_string(number) + ": not a sample: " + line);
    if (out.types.count(m[1]) == 0)
      throw std::runtime_error("line " + std::to_string(number) + ": sample before its TYPE: " + line);
    const std::string key = m[1].str() + m[2].str();
    out.samples[key] = std::stod(m[5].str());
  }
  return out;
}

}  // namespace afsd::test
