// The fault suite, stage side: what each stage does when the disk fills, when
// it is interrupted or killed, when its output names one of its inputs, when an
// artifact is truncated or has damaged bytes, and when the parts of an artifact
// chain do not belong together. Every case asserts the same contract: a
// non-zero exit with one line naming the file and the cause, no crash, no
// temporary or partial file left, and (where the stage is rerun) the same bytes
// as an uninterrupted run.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "test_support.hpp"

extern char** environ;

using namespace semloc::test;

namespace {

/// A tiny real chain, made once for the whole suite: synth frames, then
/// detect, describe, cluster, encode, train, classify.
struct Chain {
  TempDir dir{"faults"};
  std::string manifest, kp, kp_test, desc, desc_test, dict, hist, hist_test, model, pred;
  Chain() {
    manifest = dir / "demo/manifest.json";
    kp = dir / "kp-train.h5";
    kp_test = dir / "kp-test.h5";
    desc = dir / "d-train.h5";
    desc_test = dir / "d-test.h5";
    dict = dir / "dict.h5";
    hist = dir / "h-train.h5";
    hist_test = dir / "h-test.h5";
    model = dir / "model.h5";
    pred = dir / "pred.h5";
    must(bin("synth") + " --out " + (dir / "demo") + " --width 160 --height 120 --frames 16 --seed 7");
    for (auto [seq, k, d, h] : {std::tuple{"train", kp, desc, hist}, std::tuple{"test", kp_test, desc_test, hist_test}}) {
      must(bin("detect") + " --quiet --manifest " + manifest + " --sequence " + seq + " --detector us --out " + k);
      must(bin("describe") + " --quiet --manifest " + manifest + " --keypoints " + k + " --feature fpfh --out " + d);
      if (std::string(seq) == "train") must(bin("cluster") + " --quiet --descriptors " + d + " -k 8 --out " + dict);
      must(bin("encode") + " --quiet --descriptors " + d + " --dictionary " + dict + " --out " + h);
    }
    must(bin("train") + " --histograms " + hist + " --classifier knn --out " + model);
    must(bin("classify") + " --quiet --model " + model + " --histograms " + hist_test + " --out " + pred);
  }
  static void must(const std::string& cmd) {
    auto r = run(cmd + " 2>&1");
    if (r.exit_code != 0) throw std::runtime_error(cmd + " failed:\n" + r.output);
  }
  /// Every stage that writes an artifact, writing to `out` (its own file name
  /// is appended): name, command.
  std::vector<std::pair<std::string, std::string>> writers(const std::string& out_dir) const {
    return {
        {"detect", bin("detect") + " --quiet --manifest " + manifest + " --sequence train --detector us --out " + out_dir + "/kp.h5"},
        {"describe", bin("describe") + " --quiet --manifest " + manifest + " --keypoints " + kp + " --feature fpfh --out " + out_dir + "/d.h5"},
        {"merge", bin("merge") + " --quiet --out " + out_dir + "/m.h5 " + desc},
        {"cluster", bin("cluster") + " --quiet --descriptors " + desc + " -k 8 --out " + out_dir + "/dict.h5"},
        {"encode", bin("encode") + " --quiet --descriptors " + desc + " --dictionary " + dict + " --out " + out_dir + "/h.h5"},
        {"train", bin("train") + " --histograms " + hist + " --classifier svm --out " + out_dir + "/model.h5"},
        {"classify", bin("classify") + " --quiet --model " + model + " --histograms " + hist_test + " --out " + out_dir + "/pred.h5"},
        {"score", bin("score") + " --predictions " + pred + " --out-dir " + out_dir + "/report"},
    };
  }
};

Chain& chain() {
  static Chain c;
  return c;
}

std::vector<std::string> filesUnder(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file()) out.push_back(it->path().string());
  return out;
}

/// Exit with a message naming `file` and containing `what`; no crash; nothing left in `dir`
/// except what `keep` allows.
void expectCleanFailure(const RunResult& r, const std::string& cmd, const std::string& file, const std::string& what,
                        const std::string& dir) {
  EXPECT_NE(r.exit_code, 0) << cmd << "\n" << r.output;
  EXPECT_LT(r.exit_code, 128) << "crashed or killed: " << cmd << "\n" << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << "must name " << file << ": " << cmd << "\n" << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << "must say '" << what << "': " << cmd << "\n" << r.output;
  EXPECT_EQ(r.output.find("HDF5-DIAG"), std::string::npos) << "HDF5's own error stack printed:\n" << r.output;
  for (const auto& f : filesUnder(dir)) ADD_FAILURE() << cmd << " left " << f;
}

/// Start `cmd` with sh (default signal dispositions, unlike a shell's background job).
pid_t spawnShell(const std::string& cmd) {
  pid_t pid = 0;
  const char* argv[] = {"/bin/sh", "-c", nullptr, nullptr};
  std::string line = "exec " + cmd + " >/dev/null 2>&1";
  argv[2] = line.c_str();
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t def;
  sigemptyset(&def);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&def, s);
  posix_spawnattr_setsigdefault(&attr, &def);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  if (posix_spawn(&pid, "/bin/sh", nullptr, &attr, const_cast<char* const*>(argv), environ) != 0) pid = -1;
  posix_spawnattr_destroy(&attr);
  return pid;
}

bool waitForTemp(const std::string& dir, pid_t pid) {
  for (int i = 0; i < 2000; ++i) {
    for (const auto& f : filesUnder(dir))
      if (f.find(".tmp-") != std::string::npos) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

std::string copyBytes(const std::string& from, const std::string& to) {
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  return to;
}

}  // namespace

// ---------------------------------------------------------------- full disk

// A file over `ulimit -f` fails its writes (EFBIG) exactly as on a full disk.
// Runs everywhere (no mount needed).
TEST(FaultFullDisk, FileSizeLimitIsAWriteErrorForEveryStage) {
  auto& c = chain();
  TempDir out("fullfsize");
  for (const auto& [name, cmd] : c.writers(out.path().string())) {
    const std::string full = "bash -c 'ulimit -f 1; exec " + cmd + "' 2>&1";
    auto r = run(full);
    if (name == "score" || name == "train") {
      // score's text files may fit in the limit; train's libsvm model text may not (named "libsvm")
      EXPECT_LT(r.exit_code, 128) << r.output;
      EXPECT_EQ(r.output.find("HDF5-DIAG"), std::string::npos) << r.output;
      fs::remove_all(out / "report");
      EXPECT_FALSE(fs::exists(out / "model.h5"));
      for (const auto& f : filesUnder(out.path().string())) ADD_FAILURE() << full << " left " << f;
      continue;
    }
    expectCleanFailure(r, full, out.path().string(), "disk full", out.path().string());
  }
}

// A real full file system: a small tmpfs filled to the last byte.
TEST(FaultFullDisk, FullTmpfsIsAWriteErrorForEveryStage) {
  auto& c = chain();
  TempDir mnt("fulltmpfs");
  if (geteuid() != 0 || mount("tmpfs", mnt.path().c_str(), "tmpfs", 0, "size=48m") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root and CAP_SYS_ADMIN): the full-disk case is covered by "
                    "FileSizeLimitIsAWriteErrorForEveryStage only";
  struct Unmount {
    std::string p;
    ~Unmount() { umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt.path().string()};
  {
    std::ofstream fill(mnt / "filler", std::ios::binary);
    std::string block(4096, 'x');
    while (fill.write(block.data(), block.size())) {
    }
  }
  const std::string dir = mnt / "out";
  fs::create_directories(dir);
  for (const auto& [name, cmd] : c.writers(dir)) {
    auto r = run(cmd + " 2>&1");
    expectCleanFailure(r, cmd, dir, name == "score" ? "cannot write" : "disk full", dir);
    fs::remove_all(dir + "/report");
  }
  // free the disk: the same commands now succeed
  fs::remove(mnt / "filler");
  for (const auto& [name, cmd] : c.writers(dir)) EXPECT_EQ(run(cmd + " 2>&1").exit_code, 0) << cmd;
}

// ------------------------------------------------------------- signals, kill

TEST(FaultSignals, InterruptedStagesLeaveNoTemporaryFile) {
  auto& c = chain();
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    TempDir out("signal");
    // describe pfhrgb, one thread: long enough to be caught mid-write
    const std::string cmd = bin("describe") + " --threads 1 --quiet --manifest " + c.manifest + " --keypoints " + c.kp +
                            " --feature pfhrgb --param surface_voxel=0 --out " + (out / "d.h5");
    pid_t pid = spawnShell(cmd);
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(waitForTemp(out.path().string(), pid)) << "describe finished before its temporary file was seen";
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig << ": status " << status;
    for (const auto& f : filesUnder(out.path().string())) ADD_FAILURE() << "signal " << sig << " left " << f;
  }
}

// SIGKILL cannot be caught: the temporary file stays, under a name Make never
// takes for the target, and the next run of the stage removes it and writes
// the same bytes as an uninterrupted run.
TEST(FaultSignals, KilledStageIsCleanedUpByTheRerunWithTheSameBytes) {
  auto& c = chain();
  TempDir out("sigkill");
  const std::string cmd = bin("describe") + " --threads 1 --quiet --manifest " + c.manifest + " --keypoints " + c.kp +
                          " --feature fpfh --param surface_voxel=0 --out " + (out / "d.h5");
  pid_t pid = spawnShell(cmd);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(waitForTemp(out.path().string(), pid));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_FALSE(fs::exists(out / "d.h5"));
  ASSERT_EQ(filesUnder(out.path().string()).size(), 1u) << "the killed stage's temporary file";
  auto r = run(cmd + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(filesUnder(out.path().string()), std::vector<std::string>{out / "d.h5"});
  r = run(bin("describe") + " --threads 2 --quiet --manifest " + c.manifest + " --keypoints " + c.kp +
          " --feature fpfh --param surface_voxel=0 --out " + (out / "ref.h5") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(sameBytes(out / "d.h5", out / "ref.h5"));
}

// ---------------------------------------------------- an output names an input

TEST(FaultPaths, AnOutputThatNamesAnInputIsRefusedAndTheInputKept) {
  auto& c = chain();
  TempDir d("outin");
  const std::string desc = copyBytes(c.desc, d / "d.h5"), dict = copyBytes(c.dict, d / "dict.h5");
  fs::create_directories(d / "sub");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {bin("cluster") + " --descriptors " + desc + " -k 4 --out " + desc, desc},
      {bin("cluster") + " --descriptors " + desc + " -k 4 --out " + (d / "sub/../d.h5"), desc},
      {bin("encode") + " --descriptors " + desc + " --dictionary " + dict + " --out " + dict, dict},
  };
  for (const auto& [cmd, victim] : cases) {
    const std::string before = readText(victim);
    auto r = run(cmd + " 2>&1");
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("same file"), std::string::npos) << r.output;
    EXPECT_EQ(readText(victim), before) << victim << " was changed";
  }
}

// ------------------------------------------------- truncated, damaged artifacts

namespace {
struct Consumer {
  std::string artifact;  // the input that gets damaged
  std::string cmd;       // with @IN@ for the damaged copy and @OUT@ for the output
};
std::vector<Consumer> consumers(const Chain& c) {
  return {
      {c.kp, bin("describe") + " --quiet --manifest " + c.manifest + " --keypoints @IN@ --feature fpfh --out @OUT@"},
      {c.desc, bin("encode") + " --quiet --descriptors @IN@ --dictionary " + c.dict + " --out @OUT@"},
      {c.desc, bin("merge") + " --quiet --out @OUT@ @IN@"},
      {c.dict, bin("encode") + " --quiet --descriptors " + c.desc + " --dictionary @IN@ --out @OUT@"},
      {c.hist, bin("train") + " --histograms @IN@ --classifier knn --out @OUT@"},
      {c.model, bin("classify") + " --quiet --model @IN@ --histograms " + c.hist_test + " --out @OUT@"},
      {c.hist_test, bin("classify") + " --quiet --model " + c.model + " --histograms @IN@ --out @OUT@"},
      {c.pred, bin("score") + " --predictions @IN@ --out-dir @OUT@"},
  };
}
std::string fill(std::string cmd, const std::string& in, const std::string& out) {
  cmd.replace(cmd.find("@IN@"), 4, in);
  cmd.replace(cmd.find("@OUT@"), 5, out);
  return cmd;
}
}  // namespace

TEST(FaultArtifacts, TruncatedArtifactsAreRefusedNamingTheFile) {
  auto& c = chain();
  for (const auto& k : consumers(c)) {
    const auto size = fs::file_size(k.artifact);
    for (std::uintmax_t keep : {std::uintmax_t{0}, std::uintmax_t{100}, size / 2, size - 1}) {
      TempDir d("trunc");
      const std::string in = copyBytes(k.artifact, d / "in.h5");
      fs::resize_file(in, keep);
      const std::string out = d / "out/o.h5";
      const std::string cmd = fill(k.cmd, in, out);
      auto r = run(cmd + " 2>&1");
      fs::remove(in);
      expectCleanFailure(r, cmd, in, "", d.path().string());
    }
  }
}

// A damaged byte anywhere in an artifact is either refused (its data carry
// Fletcher32, its metadata the HDF5 1.10 format's checksums, its strings an
// XXH3 digest) or harmless: the consumer's output is then byte-identical to
// that of the intact artifact. Never a different result with exit 0.
TEST(FaultArtifacts, BitFlipsAreRefusedOrHarmless) {
  auto& c = chain();
  // the content of an output without the input hashes its provenance records
  auto content = [](const std::string& out) {
    const std::string text = fs::is_directory(out) ? readText(out + "/report.json")
                                                   : run("h5dump " + out + " 2>&1").output;
    std::string kept, line;
    std::istringstream in(text);
    while (std::getline(in, line))
      if (line.find("xxh3_64") == std::string::npos) kept += line + "\n";
    return kept;
  };
  int total_refused = 0, total_harmless = 0;
  for (const auto& k : consumers(c)) {
    TempDir d("flip");
    const std::string in = d / "in.h5", out = d / "out/o.h5";
    const std::string bytes = readText(k.artifact);
    writeText(in, bytes);
    auto r = run(fill(k.cmd, in, out) + " 2>&1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string ref = content(out);
    fs::remove_all(d / "out");
    const std::size_t n = bytes.size(), trials = 24;
    int refused = 0, harmless = 0;
    for (std::size_t t = 0; t < trials; ++t) {
      const std::size_t pos = (t * 2654435761u + 17) % n;  // spread over the whole file
      std::string damaged = bytes;
      damaged[pos] = static_cast<char>(damaged[pos] ^ (1 << (t % 8)));
      writeText(in, damaged);
      r = run(fill(k.cmd, in, out) + " 2>&1");
      ASSERT_LT(r.exit_code, 128) << "crash on byte " << pos << " of " << k.artifact << "\n" << r.output;
      if (r.exit_code != 0) {
        ++refused;
        EXPECT_NE(r.output.find(in), std::string::npos) << "byte " << pos << ": " << r.output;
        EXPECT_FALSE(fs::exists(out)) << "byte " << pos << " of " << k.artifact;
      } else {
        ++harmless;
        EXPECT_EQ(content(out), ref) << "byte " << pos << " of " << k.artifact << " changed the result with exit 0";
      }
      fs::remove_all(d / "out");
    }
    std::cout << "[          ] " << fs::path(k.artifact).filename().string() << " (" << n << " bytes): " << refused
              << " refused, " << harmless << " harmless of " << trials << " damaged bytes\n";
    total_refused += refused;
    total_harmless += harmless;
  }
  std::cout << "[          ] all: " << total_refused << " refused, " << total_harmless << " harmless\n";
}

// --------------------------------------------- a chain that does not belong

TEST(FaultChain, PartsThatDoNotBelongTogetherAreRefused) {
  auto& c = chain();
  TempDir d("chain");
  // test descriptors made with another support radius than the dictionary's training descriptors
  auto r = run(bin("describe") + " --quiet --manifest " + c.manifest + " --keypoints " + c.kp_test +
               " --feature fpfh --param radius=0.06 --out " + (d / "d-r6.h5") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("encode") + " --quiet --descriptors " + (d / "d-r6.h5") + " --dictionary " + c.dict + " --out " +
          (d / "h.h5") + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("made differently"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("radius"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "h.h5"));
  // another detector's keypoints under the same feature
  r = run(bin("detect") + " --quiet --manifest " + c.manifest + " --sequence test --detector harris3d --out " +
          (d / "kh.h5") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("describe") + " --quiet --manifest " + c.manifest + " --keypoints " + (d / "kh.h5") +
          " --feature fpfh --out " + (d / "dh.h5") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("encode") + " --quiet --descriptors " + (d / "dh.h5") + " --dictionary " + c.dict + " --out " +
          (d / "h.h5") + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("detector"), std::string::npos) << r.output;
  // keypoints of the test sequence described against the train sequence's manifest entry are a
  // different sequence: the keypoints' frames decide, and the result names them
  // dictionary of another feature
  r = run(bin("describe") + " --quiet --manifest " + c.manifest + " --keypoints " + c.kp_test +
          " --feature pfh --param surface_voxel=0.02 --out " + (d / "dp.h5") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("encode") + " --quiet --descriptors " + (d / "dp.h5") + " --dictionary " + c.dict + " --out " +
          (d / "h.h5") + " 2>&1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("dictionary is of fpfh"), std::string::npos) << r.output;
  // a data gap is a result: exit 3 and the cause beside the output
  r = run(bin("cluster") + " --quiet --descriptors " + c.desc + " -k 100000000 --out " + (d / "big.h5") + " 2>&1");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_FALSE(fs::exists(d / "big.h5"));
  ASSERT_TRUE(fs::exists(d / "big.h5.gap"));
  EXPECT_NE(readText(d / "big.h5.gap").find("descriptors < K = 100000000"), std::string::npos);
  r = run(bin("cluster") + " --quiet --descriptors " + c.desc + " -k 4 --out " + (d / "big.h5") + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(d / "big.h5.gap")) << "a stage that succeeds removes its stale gap";
}

// ------------------------------------------------------------- option errors

TEST(FaultOptions, UsageErrorsExit2InOneLineWithoutHugeBounds) {
  TempDir d("usage");
  for (const std::string args : {"-k 0", "-k -3", "-k 12345678901234567890123", "-k abc", "--threads -1",
                                 "--no-such-option"}) {
    const std::string cmd = bin("cluster") + " --descriptors x.h5 --out " + (d / "o.h5") + " " + args + " 2>&1";
    auto r = run(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("usage error"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("000000000000000000000"), std::string::npos) << "a huge bound printed:\n" << r.output;
    EXPECT_LE(countOf(r.output, "\n"), 2u) << r.output;
  }
  // normal parameters are checked before the first frame
  auto r = run(bin("describe") + " --keypoints /nonexistent.h5 --feature fpfh --normal-param normal_smoothing=-1 --out " +
               (d / "o.h5") + " 2>&1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("normal_smoothing must be"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("/nonexistent.h5:"), std::string::npos) << "checked before reading:\n" << r.output;
}

// Integers are plain decimals on every stage ("050" is not octal 40), and the
// rules across options (check()) are usage errors found before any file is read.
TEST(FaultOptions, IntegersArePlainDecimalsAndOptionRulesAreUsageErrors) {
  TempDir d("usage");
  const std::string missing = d / "missing.h5";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {bin("validate") + " --histograms " + missing + " --classifier knn --out " + (d / "v.json") + " --folds 050",
       "leading zero"},
      {bin("validate") + " --histograms " + missing + " --classifier knn --out " + (d / "v.json") + " --seed 050",
       "leading zero"},
      {bin("validate") + " --histograms " + missing + " --classifier knn --out " + (d / "v.json") + " --seed 0x10",
       "not a decimal integer"},
      {bin("train") + " --histograms " + missing + " --classifier knn --out " + (d / "m.h5") + " --seed 050",
       "leading zero"},
      {bin("train") + " --histograms " + missing + " --classifier knn --out " + (d / "m.h5") + " --seed -1",
       "negative"},
      {bin("train") + " --histograms " + missing + " --classifier knn --out " + (d / "m.h5") +
           " --calibration-folds 010",
       "leading zero"},
      {bin("train") + " --histograms " + missing + " --classifier knn --out " + (d / "m.h5") +
           " --calibration-folds 1",
       "--calibration-folds must be 0 (none) or at least 2, got 1"},
      {bin("validate") + " --histograms " + missing + " --classifier knn --out " + (d / "v.json") + " --folds 1",
       "--folds must be at least 2, got 1"},
      {bin("cluster") + " --descriptors " + missing + " --out " + (d / "c.h5") + " --max-iterations 012",
       "leading zero"},
  };
  for (const auto& [cmd, what] : cases) {
    auto r = run(cmd + " 2>&1");
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("usage error"), std::string::npos) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << cmd << "\n" << r.output;
    EXPECT_EQ(r.output.find(missing), std::string::npos) << "refused before reading:\n" << r.output;
    EXPECT_LE(countOf(r.output, "\n"), 2u) << r.output;
  }
}
