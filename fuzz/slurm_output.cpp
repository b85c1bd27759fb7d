// libFuzzer target: what lfdemd parses of the Slurm tools' output (server slurm_commands.hpp):
// squeue lines (parse_squeue), the lfdem job names in them (parse_slurm_job_name), their states
// (slurm_state_alive), the id printed by `sbatch --parsable` (parse_sbatch_id) and the one-line
// error text (ProcessResult::one_line). Checks: every entry has a non-empty id and fields free of
// '|' and newlines, and a job name that parses is made again by slurm_job_name when its attempt
// is written without leading zeros.
#include <cstddef>
#include <cstdint>
#include <string>

#include "lfdem/server/slurm_commands.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace sv = lfdem::server;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const sv::SlurmJobEntry& e : sv::parse_squeue(text)) {
    if (e.id.empty()) __builtin_trap();
    for (const std::string* f : {&e.id, &e.name, &e.state, &e.reason})
      if (f->find_first_of("|\n") != std::string::npos) __builtin_trap();
    (void)sv::slurm_state_alive(e.state);
    if (auto n = sv::parse_slurm_job_name(e.name)) {
      if (n->second < 0) __builtin_trap();
      const std::string again = sv::slurm_job_name(n->first, n->second);
      const std::string tail = e.name.substr(e.name.rfind('-') + 1);
      if ((tail.size() == 1 || tail[0] != '0') && again != e.name) __builtin_trap();
    }
  }
  (void)sv::parse_slurm_job_name(text);
  const std::string sid = sv::parse_sbatch_id(text);
  if (sid.size() > text.size() || sid.find_first_of(";\n") != std::string::npos) __builtin_trap();
  sv::ProcessResult r;
  r.exit_code = 1;
  r.err = text;
  if (r.one_line().find('\n') != std::string::npos) __builtin_trap();
  (void)sv::split_words(text);
  return 0;
}
