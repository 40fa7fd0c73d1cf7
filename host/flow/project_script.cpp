#include "host/flow/project_script.h"

#include "host/support/errors.h"
#include "host/support/install_paths.h"
#include "host/support/provenance.h"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace sss {

void run_project_script(const std::string& script, const std::vector<std::string>& args) {
  std::string command = shell_quoted(python_interpreter());
  command.append(" ").append(shell_quoted(project_root() + "/scripts/" + script));
  for (const std::string& arg : args) command.append(" ").append(shell_quoted(arg));
  std::fprintf(stderr, "sss: %s\n", command.c_str());
  const int status = std::system(command.c_str());
  // The scripts exit 2 on bad input, as sss does (README "Exit status"): the message is theirs.
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) throw InputError("scripts/" + script + " refused its input (see above)");
  if (status != 0) throw std::runtime_error("scripts/" + script + " failed (exit status " + std::to_string(status) + ")");
}

}  // namespace sss
