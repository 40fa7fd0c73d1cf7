#include "host/cli/cli.h"
#include "host/support/errors.h"

#include <sstream>
#include <stdexcept>

namespace sss {

CommandLine::CommandLine(const std::vector<std::string>& args, const std::vector<OptionSpec>& specs) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    // "-h" is "--help"; "--name=value" is "--name value" (the value may then start with "--").
    const std::string arg = args[i] == "-h" ? "--help" : args[i];
    if (arg.rfind("--", 0) != 0) throw InputError("unexpected argument '" + arg + "' (options start with --)");
    const std::size_t equals = arg.find('=');
    const std::string name = arg.substr(2, equals == std::string::npos ? std::string::npos : equals - 2);
    const OptionSpec* spec = nullptr;
    for (const OptionSpec& s : specs)
      if (s.name == name) spec = &s;
    if (!spec) throw InputError("unknown option '--" + name + "' (see --help)");
    if (equals != std::string::npos) {
      if (spec->value_name.empty()) throw InputError("option '--" + name + "' takes no value (got '" + arg + "')");
      values_[name] = arg.substr(equals + 1);
    } else if (spec->value_name.empty()) {
      values_[name] = "";
    } else if (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0) {
      values_[name] = args[++i];
    } else if (spec->value_optional) {
      values_[name] = "";
    } else {
      throw InputError("option '" + arg + "' needs a value (" + spec->value_name + ")");
    }
  }
}

std::optional<std::string> CommandLine::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

namespace {

// The whole of `text` as a number (std::stoi / std::stod), or an error naming the option.
template <class T, class Parse>
T parse_whole(const std::string& option, const std::string& text, Parse parse, const char* kind) {
  try {
    std::size_t used = 0;
    const T value = parse(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw InputError("option '--" + option + "': '" + text + "' is not " + kind);
}

}  // namespace

int CommandLine::get_int(const std::string& name, int fallback) const {
  const auto value = get(name);
  if (!value) return fallback;
  return parse_whole<int>(name, *value, [](const std::string& t, std::size_t* used) { return std::stoi(t, used); },
                          "an integer");
}

double CommandLine::get_double(const std::string& name, double fallback) const {
  const auto value = get(name);
  if (!value) return fallback;
  return parse_whole<double>(name, *value, [](const std::string& t, std::size_t* used) { return std::stod(t, used); },
                             "a number");
}

std::string usage(const std::string& command, const std::string& summary, const std::vector<OptionSpec>& specs) {
  std::ostringstream out;
  out << "usage: sss " << command << " [options]\n\n" << summary << "\n\noptions:\n";
  for (const OptionSpec& s : specs) {
    std::string left = "  --" + s.name;
    if (!s.value_name.empty()) left += s.value_optional ? " [" + s.value_name + "]" : " " + s.value_name;
    if (left.size() < 28) left.resize(28, ' ');
    else left += "\n" + std::string(28, ' ');
    out << left << s.help << "\n";
  }
  return out.str();
}

}  // namespace sss
