// shearflow: the local command line. Dispatches to one subcommand.
#include <cstdio>
#include <cstring>
#include <exception>

#include "commands.hpp"

namespace {

struct Subcommand {
  const char* name;
  int (*handler)(int, char**);
  const char* summary;
};

const Subcommand kSubcommands[] = {
    {"run", shearflow::cli::run_command, "run one experiment locally: --spec SPEC.json --out DIR"},
    {"export", shearflow::cli::export_command,
     "write the prepared configuration: --spec SPEC.json --format lammps|xyz --out FILE"},
    {"bench", shearflow::cli::bench_command, "time the standard system against LAMMPS [--json]"},
    {"submit", shearflow::cli::submit_command,
     "submit a sweep: --server URL SWEEP.json [--seeds N]"},
    {"retry", shearflow::cli::retry_command,
     "queue failed/cancelled jobs again: --server URL [--sweep ID] [JOB_ID ...]"},
    {"status", shearflow::cli::status_command, "show the server's status: --server URL"},
    {"jobs", shearflow::cli::jobs_command, "list jobs: --server URL [--sweep ID]"},
    {"slurm", shearflow::cli::slurm_command,
     "the sbatch line for a worker array sized to the queue: --server URL [--submit]"},
    {"table", shearflow::cli::table_command,
     "print an aggregate table: tl|tl_phi|tl_bn|stress|delta_t|ts|tg --server URL --phi X [--csv]"},
};

void print_usage() {
  std::fprintf(stderr, "usage: shearflow COMMAND [OPTIONS]\n\ncommands:\n");
  for (const auto& command : kSubcommands) {
    std::fprintf(stderr, "  %-8s %s\n", command.name, command.summary);
  }
  std::fprintf(stderr,
               "\nThe server commands take https:// URLs, and --ca-cert FILE (PEM) to trust\n"
               "a private CA instead of the system's trust store.\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    print_usage();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& command : kSubcommands) {
    if (!std::strcmp(argv[1], command.name)) {
      try {
        return command.handler(argc - 1, argv + 1);
      } catch (const std::exception& error) {
        std::fprintf(stderr, "shearflow %s: error: %s\n", command.name, error.what());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "shearflow: unknown command '%s'\n\n", argv[1]);
  print_usage();
  return 2;
}
