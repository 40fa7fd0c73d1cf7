// A small command-line parser: "--name value", "--name=value" and "--flag" options ("-h" for
// "--help"), with the value of an option optional where declared, and errors that name the option.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sss {

struct OptionSpec {
  std::string name;        // without the leading "--"
  std::string value_name;  // empty for a flag
  std::string help;
  bool value_optional = false;  // "--compare" alone or "--compare MODE"
};

class CommandLine {
 public:
  // Throws std::runtime_error for an unknown option or a missing value.
  CommandLine(const std::vector<std::string>& args, const std::vector<OptionSpec>& specs);
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::optional<std::string> get(const std::string& name) const;
  int get_int(const std::string& name, int fallback) const;
  double get_double(const std::string& name, double fallback) const;

 private:
  std::map<std::string, std::string> values_;
};

std::string usage(const std::string& command, const std::string& summary, const std::vector<OptionSpec>& specs);

}  // namespace sss
