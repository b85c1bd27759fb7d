// The command lines of lfdem and the engine benchmarks (CLI11): --help lists every flag with
// exit status 0, and a bad value or an unknown flag exits 2 with an error naming the flag.
// Runs the real binaries; nothing is simulated (every case is rejected or answered before).
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

struct Outcome {
  int status = -1;
  std::string out, err;
};

// Runs `binary args` in a shell, stdout and stderr captured apart.
Outcome run(const std::string& binary, const std::string& args) {
  // Named after the process: ctest runs tests two at a time, each in a process of its own.
  const std::string base = ::testing::TempDir() + "lfdem_cli_flags_" + std::to_string(getpid());
  const std::string cmd = "'" + binary + "' " + args + " >'" + base + ".out' 2>'" + base + ".err'";
  const int raw = std::system(cmd.c_str());
  Outcome o;
  o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  for (auto [path, text] : {std::pair{base + ".out", &o.out}, std::pair{base + ".err", &o.err}}) {
    if (FILE* f = std::fopen(path.c_str(), "r")) {
      char buf[4096];
      for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text->append(buf, n);
      std::fclose(f);
    }
    std::remove(path.c_str());
  }
  return o;
}

struct Help {
  const char* binary;
  const char* args;
  std::vector<std::string> flags;
};

TEST(CommandLines, HelpListsEveryFlagAndExitsZero) {
  const Help cases[] = {
      {LFDEM_BINARY, "run --help", {"SPEC.json", "--out", "--threads"}},
      {LFDEM_BINARY, "generate --help",
       {"--particles", "--phi", "--size-ratio", "--large-fraction", "--seed", "--out"}},
      {LFDEM_BINARY, "fit-jamming --help",
       {"FILE.csv", "--stress-min", "--stress-max", "--rate-min", "--rate-max", "--weights",
        "--exponent", "--prefactor", "--seed"}},
      {LFDEM_BINARY, "fit-wyart-cates --help", {"FILE.csv", "--weights"}},
      {LFDEM_BENCH_BINARY, "--help",
       {"--strain", "--particles", "--stress", "--direct", "--skin", "--refactor-iterations",
        "--threads"}},
      {LFDEM_FLOW_CURVE_BINARY, "--help",
       {"--particles", "--phi", "--size-ratio", "--large-fraction", "--strain", "--discard",
        "--stresses", "--threads", "--seed"}},
      {LFDEM_CORES_BINARY, "--help", {"--cpus", "--repeats"}},
  };
  for (const Help& h : cases) {
    const Outcome o = run(h.binary, h.args);
    EXPECT_EQ(o.status, 0) << h.args << ": " << o.err;
    for (const std::string& f : h.flags) EXPECT_NE(o.out.find(f), std::string::npos) << h.args << " lacks " << f << ":\n" << o.out;
  }
  // The defaults shown are the ones used.
  EXPECT_NE(run(LFDEM_BINARY, "generate --help").out.find("--size-ratio FLOAT:FINITE=3"),
            std::string::npos);
}

struct Bad {
  const char* binary;
  const char* args;
  const char* says;  // the error must contain this: the flag, and the reason
};

TEST(CommandLines, BadValuesExitTwoNamingTheFlag) {
  const Bad cases[] = {
      {LFDEM_BINARY, "generate --particles x --phi 0.5 -o c.dat", "--particles"},
      {LFDEM_BINARY, "generate --particles 1 --phi 0.5 -o c.dat", "--particles"},
      {LFDEM_BINARY, "generate --particles 30 --phi nan -o c.dat", "--phi: 'nan' is not a finite"},
      {LFDEM_BINARY, "generate --particles 30 --phi 0.5 --seed -3 -o c.dat",
       "--seed: '-3' is not a non-negative integer"},
      {LFDEM_BINARY, "generate --particles 30 --phi 0.5 --size-ratio big -o c.dat", "--size-ratio"},
      {LFDEM_BINARY, "generate --particles 30 --phi 0.5 -o a.dat --out b.dat", "--out"},
      {LFDEM_BINARY, "generate --particles 30 --phi 0.5 --bogus 1 -o c.dat", "--bogus"},
      {LFDEM_BINARY, "generate --particles 30 -o c.dat", "--phi is required"},
      {LFDEM_BINARY, "run spec.json", "--out is required"},
      {LFDEM_BINARY, "run spec.json --out d --bogus", "--bogus"},
      {LFDEM_BINARY, "run spec.json --out d --threads 0", "--threads"},
      {LFDEM_BINARY, "run spec.json --out d --threads two", "--threads"},
      {LFDEM_BINARY, "fit-jamming", "FILE.csv is required"},
      {LFDEM_BINARY, "fit-jamming t.csv --weights all", "--weights"},
      {LFDEM_BINARY, "fit-jamming t.csv --stress-min nan", "--stress-min: 'nan' is not a finite"},
      {LFDEM_BINARY, "fit-wyart-cates", "FILE.csv is required"},
      {LFDEM_BENCH_BINARY, "--strain -1", "--strain"},
      {LFDEM_BENCH_BINARY, "--particles 200,x", "--particles"},
      {LFDEM_BENCH_BINARY, "--refactor-iterations many", "--refactor-iterations"},
      {LFDEM_BENCH_BINARY, "--bogus", "--bogus"},
      {LFDEM_BENCH_BINARY, "--threads 0", "--threads"},
      {LFDEM_FLOW_CURVE_BINARY, "--stresses 1,-2", "--stresses"},
      {LFDEM_FLOW_CURVE_BINARY, "--threads 0", "--threads"},
      {LFDEM_FLOW_CURVE_BINARY, "--phi 0.9", "--phi"},
      {LFDEM_FLOW_CURVE_BINARY, "--bogus 1", "--bogus"},
      {LFDEM_CORES_BINARY, "--cpus 0,0", "--cpus: the two CPUs must differ"},
      {LFDEM_CORES_BINARY, "--cpus 0", "--cpus"},
      {LFDEM_CORES_BINARY, "--repeats 0", "--repeats"},
  };
  for (const Bad& b : cases) {
    const Outcome o = run(b.binary, b.args);
    EXPECT_EQ(o.status, 2) << b.args << ": " << o.err;
    EXPECT_NE(o.err.find(std::string("error: ")), std::string::npos) << b.args << ": " << o.err;
    EXPECT_NE(o.err.find(b.says), std::string::npos) << b.args << " -> " << o.err;
    EXPECT_TRUE(o.out.empty()) << b.args << ": " << o.out;
  }
}

}  // namespace
