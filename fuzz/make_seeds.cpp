// Writes the seed inputs of the checkpoint_reader and results_log targets into DIR: a real
// checkpoint of a small state (write_checkpoint) and a results log of a few rows. Run once by
// hand (fuzz/run.sh seeds); the outputs are committed under fuzz/corpus/.
#include <cstdio>
#include <string>

#include "lfdem/sample.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/env.hpp"
#include "results_log.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  auto env = lfdem::store::make_posix_env();
  lfdem::EngineState s;
  s.radii = {1.0, 1.4};
  s.positions = {1, 1, 1, 3.2, 1.1, 0.9};
  s.displacement = {0.01, 0, 0, -0.02, 0, 0};
  s.box = {6, 6, 6};
  s.lees_edwards_shift = 0.3;
  s.strain = 0.5;
  s.time = 0.5;
  s.dt = 1e-3;
  s.shear_rate = 1;
  s.max_contact_velocity = 0.02;
  s.steps = 500;
  s.output_index = 6;
  s.pair_i = {0};
  s.pair_j = {1};
  s.pair_contact = {1};
  s.pair_stretch = {0.001, 0, -0.002};
  s.rng_state = "5489";
  auto w = lfdem::store::write_checkpoint(*env, dir, s, R"({"strain":1})", "fuzz-seed");
  if (!w.ok()) {
    std::fprintf(stderr, "checkpoint: %s\n", w.status().to_string().c_str());
    return 1;
  }
  namespace rl = lfdem::store::results_log;
  const auto cols = rl::current_columns();
  std::vector<double> values;
  for (int row = 0; row < 3; ++row)
    for (std::size_t c = 0; c < cols.size(); ++c) values.push_back(0.1 * row + c);
  const std::string log = rl::encode_header(cols) + rl::encode_records(values, cols.size());
  if (auto st = env->write_file(lfdem::store::join_path(dir, "results.log"), log); !st.ok()) {
    std::fprintf(stderr, "log: %s\n", st.to_string().c_str());
    return 1;
  }
  std::printf("%s\n%s\n", w->path.c_str(), lfdem::store::join_path(dir, "results.log").c_str());
  return 0;
}
