#pragma once

// One function a subcommand; argv[0] is the subcommand's name. Each returns the
// process exit status.
namespace shearflow::cli {

int run_command(int argc, char** argv);     // shearflow run
int export_command(int argc, char** argv);  // shearflow export
int bench_command(int argc, char** argv);   // shearflow bench
int submit_command(int argc, char** argv);  // shearflow submit
int retry_command(int argc, char** argv);   // shearflow retry
int status_command(int argc, char** argv);  // shearflow status
int jobs_command(int argc, char** argv);    // shearflow jobs
int table_command(int argc, char** argv);   // shearflow table
int slurm_command(int argc, char** argv);   // shearflow slurm

}  // namespace shearflow::cli
