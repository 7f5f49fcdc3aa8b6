#include "semloc/stage.hpp"

#include <pcl/console/print.h>
#include <tbb/global_control.h>
#include <H5Cpp.h>

#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <type_traits>

#include "semloc/error.hpp"
#include "semloc/files.hpp"
#include "semloc/h5io.hpp"
#include "semloc/progress.hpp"

namespace semloc {

namespace {
// CLI11 reads integers in base 0 ("050" is 40, "0x10" is 16): a number that
// reaches a path or a provenance record must mean what it says, so integers
// are plain decimals.
std::string decimalProblem(const std::string& v, bool positive, bool non_negative) {
  std::string digits = v;
  const bool negative = !digits.empty() && digits[0] == '-';
  if (!digits.empty() && (digits[0] == '-' || digits[0] == '+')) digits.erase(0, 1);
  const std::string shown = v.size() > 24 ? v.substr(0, 20) + "... (" + std::to_string(v.size()) + " characters)" : v;
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
    return "'" + shown + "' is not a decimal integer";
  if (digits.size() > 1 && digits[0] == '0') return "'" + shown + "' has a leading zero (write it without)";
  if (digits.size() > 18) return "'" + shown + "' is too large";
  if ((positive || non_negative) && negative && digits != "0") return "'" + shown + "' is negative";
  if (positive && digits == "0") return "'" + shown + "' must be at least 1";
  return {};
}

// Real numbers: finite (CLI11's NonNegativeNumber and Range let "nan" and
// "inf" through) and in [lo, hi) (hi < 0: no upper bound).
std::string realProblem(const std::string& v, double lo, double hi, const char* what) {
  try {
    std::size_t used = 0;
    const double d = std::stod(v, &used);
    if (used != v.size()) return "'" + v + "' is not a number";
    if (!std::isfinite(d) || d < lo || (hi >= 0 && d >= hi)) return "'" + v + "' must be " + what;
  } catch (const std::exception&) {
    return "'" + v + "' is not a number";
  }
  return {};
}

const CLI::Validator kFiniteNonNegative([](std::string& v) { return realProblem(v, 0, -1, "a finite number >= 0"); },
                                        "NUMBER>=0", "finite non-negative");

const CLI::Validator kDecimal([](std::string& v) { return decimalProblem(v, false, false); }, "DECIMAL", "decimal");
const CLI::Validator kPositive([](std::string& v) { return decimalProblem(v, true, false); }, "INT>0", "positive");
const CLI::Validator kNonNegative([](std::string& v) { return decimalProblem(v, false, true); }, "INT>=0",
                                  "non-negative");
}  // namespace

StageCli::StageCli(std::string name, std::string description)
    : name_(std::move(name)), app_(std::move(description), name_) {
  app_.set_version_flag("--version", std::string(SEMLOC_VERSION));
  app_.get_formatter()->column_width(34);
}

void bindSmoothGrid(CLI::App& app, SmoothGrid& grid) {
  auto join = [](const auto& values) {
    std::string s;
    for (const auto& v : values) {
      std::string item;
      if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) {
        item = v;
      } else {
        char b[32];
        std::snprintf(b, sizeof b, "%g", static_cast<double>(v));
        item = b;
      }
      s += (s.empty() ? "" : ",") + item;
    }
    return s;
  };
  // CLI11 runs each option's callback once it is parsed: a bad list is a usage error (exit 2)
  auto listOption = [&](const std::string& flag, const std::string& help, auto parse, auto& target) {
    app.add_option_function<std::string>(
            flag,
            [parse, &target, flag](const std::string& v) {
              try {
                target = parse(v, flag);
              } catch (const Error& e) {
                throw CLI::ValidationError(flag, e.what());
              }
            },
            help)
        ->default_str(join(target));
  };
  const std::string cv = " (comma-separated: chosen by block cross-validation on the training walk's out-of-fold "
                         "scores; one value fixes it)";
  listOption("--emission",
             "hmm: posterior (the calibrated scores) | likelihood (divided by the training class frequencies)" + cv,
             [](const std::string& v, const std::string& f) { return parseEmissionList(v, f); }, grid.emission);
  listOption("--transition",
             "hmm: transition model, stay (stay versus move) | symmetric (room changes counted both ways) | "
             "directed (as the training walk went)" + cv,
             [](const std::string& v, const std::string& f) { return parseTransitionList(v, f); }, grid.transition);
  listOption("--prior", "hmm: pseudo-count of the transition model and of the initial distribution" + cv,
             [](const std::string& v, const std::string& f) { return parseNumberList(v, f, false); }, grid.prior);
  listOption("--floor", "hmm: smallest emission probability of a class, in [0, 1/classes)" + cv,
             [](const std::string& v, const std::string& f) { return parseNumberList(v, f, true); }, grid.floor);
  listOption("--window", "window: frames of the majority vote, this one included (1 = the raw labels)" + cv,
             [](const std::string& v, const std::string& f) { return parseWindowList(v, f); }, grid.window);
}

const CLI::Validator& StageCli::decimal() { return kDecimal; }
const CLI::Validator& StageCli::positive() { return kPositive; }
const CLI::Validator& StageCli::nonNegative() { return kNonNegative; }
const CLI::Validator& StageCli::finiteNonNegative() { return kFiniteNonNegative; }

int& StageCli::threadsOption() {
  app_.add_option("--threads", threads_, "worker threads (0 = all cores); output does not depend on it")
      ->check(kNonNegative)
      ->capture_default_str();
  return threads_;
}

StreamOptions& StageCli::streamOptions() {
  threadsOption();
  app_.add_option("--in-flight", stream_.in_flight,
                  "frames in memory between reading and writing (0 = 2 per thread); output does not depend on it")
      ->check(kDecimal)
      ->capture_default_str();
  app_.add_flag("--quiet", quiet_, "no progress lines on stderr");
  return stream_;
}

void StageCli::shardOptions() {
  auto parser = [](bool shard) {
    return CLI::Validator(
        [shard](std::string& v) {
          try {
            FrameSelection::parse(v, shard);
          } catch (const Error& e) {
            return std::string(e.what());
          }
          return std::string();
        },
        shard ? "i/n" : "A:B");
  };
  auto* frames = app_.add_option_function<std::string>(
                         "--frames", [this](const std::string& v) { stream_.frames = FrameSelection::parse(v, false); },
                         "compute only frames [A, B) of the sequence (0-based); merge joins the parts")
                     ->check(parser(false));
  app_.add_option_function<std::string>(
          "--shard", [this](const std::string& v) { stream_.frames = FrameSelection::parse(v, true); },
          "compute only the i-th (0-based) of n contiguous parts of the sequence; merge joins them")
      ->check(parser(true))
      ->excludes(frames);
}


Json StageCli::optionsJson() const {
  Json j = Json::object();
  for (const CLI::Option* o : app_.get_options()) {
    std::string n = o->get_name(false, true);
    if (o->get_lnames().empty()) continue;
    std::string lname = o->get_lnames().front();
    if (lname == "help" || lname == "version" || lname == "threads" || lname == "in-flight" || lname == "quiet")
      continue;
    auto res = o->results();
    if (o->get_expected_max() == 0) {  // flag
      j[lname] = o->count() > 0;
    } else if (o->get_items_expected_max() > 1 || o->get_expected_max() > 1) {
      j[lname] = res;
    } else if (!res.empty()) {
      j[lname] = res.back();
    } else {
      j[lname] = o->get_default_str();
    }
  }
  return j;
}

namespace {
/// After a failed HDF5 write, leave without HDF5's exit handler, which closes
/// the damaged file again and can segfault (seen with a file size limit).
int finish(int code) {
  if (hdf5WriteFailed()) {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    std::_Exit(code);
  }
  return code;
}
}  // namespace

int StageCli::run(int argc, char** argv, const std::function<void()>& body) {
  try {
    app_.parse(argc, argv);
    for (const auto& check : checks_) check();
    checkOutputsAreNotInputs();
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app_.exit(e);  // --help, --version
    // every usage error exits 2, in one line naming the option
    std::cerr << name_ << ": usage error: " << e.what() << " (see " << name_ << " --help)\n";
    return kExitUsage;
  } catch (const Error& e) {
    std::cerr << name_ << ": usage error: " << e.what() << "\n";
    return kExitUsage;
  }
  installTempCleanup();
  removeGap();  // a stale gap of an earlier run says nothing about this one
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  // glibc raises its mmap threshold each time a large block is freed, after
  // which big per-frame buffers come from the heaps and fragment them: peak
  // RSS then creeps up with the number of frames (measured: +8.8 MB over 264
  // more frames of describe fpfh, flat with a fixed threshold). A fixed
  // threshold keeps large buffers mmapped and returned to the system on free.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  Progress::setQuiet(quiet_);
  stream_.progress = quiet_ ? "" : name_;
  std::unique_ptr<tbb::global_control> gc;
  if (threads_ > 0)
    gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads_);
  std::cerr << name_ << ": semloc " << SEMLOC_VERSION << "\n";
  for (const CLI::Option* o : app_.get_options()) {
    if (o->get_lnames().empty()) continue;
    std::string lname = o->get_lnames().front();
    if (lname == "help" || lname == "version") continue;
    std::string value;
    if (o->get_expected_max() == 0) {
      value = o->count() > 0 ? "true" : "false";
    } else if (o->count() > 0) {
      for (const auto& r : o->results()) value += (value.empty() ? "" : " ") + r;
    } else {
      value = o->get_default_str();
    }
    std::cerr << name_ << ":   --" << lname << " = " << (value.empty() ? "(unset)" : value) << "\n";
  }
  try {
    body();
  } catch (const DataGap& e) {
    std::cerr << name_ << ": gap: " << e.what() << "\n";
    writeGap(e.cause());
    return finish(kExitGap);
  } catch (const std::exception& e) {
    std::cerr << name_ << ": error: " << e.what() << "\n";
    return finish(kExitError);
  } catch (const H5::Exception& e) {  // not a std::exception; every reader should have named its file
    std::cerr << name_ << ": error: HDF5: " << e.getFuncName() << ": " << e.getDetailMsg()
              << " (a damaged or truncated input artifact?)\n";
    return finish(kExitError);
  }
  removeGap();
  return 0;
}

std::string StageCli::outPath() const {
  for (const CLI::Option* o : app_.get_options())
    if (!o->get_lnames().empty() && (o->get_lnames().front() == "out" || o->get_lnames().front() == "out-dir") &&
        o->count() > 0)
      return o->results().back();
  return {};
}

void StageCli::checkOutputsAreNotInputs() const {
  namespace fs = std::filesystem;
  const std::string out = outPath();
  if (out.empty()) return;
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  for (const CLI::Option* o : app_.get_options()) {
    if (o->get_lnames().empty()) continue;
    const std::string lname = o->get_lnames().front();
    if (lname == "out" || lname == "out-dir") continue;
    for (const auto& r : o->results()) {
      std::error_code e2;
      if (!r.empty() && fs::exists(r, e2) && fs::equivalent(r, out, e2))
        throw Error("--" + std::string(o->get_lnames().front()) + " " + r + " and --out " + out +
                    " are the same file: an output never replaces an input");
    }
  }
}

std::string StageCli::gapPath() const {
  const std::string out = outPath();
  return out.empty() ? std::string() : out + ".gap";
}

void StageCli::removeGap() const {
  const std::string g = gapPath();
  if (!g.empty()) std::remove(g.c_str());
}

void StageCli::writeGap(const std::string& cause) const {
  const std::string g = gapPath();
  if (g.empty()) return;
  try {
    writeFileAtomic(g, cause + "\n");
  } catch (const std::exception& e) {
    std::cerr << name_ << ": error: " << e.what() << "\n";
  }
}

void StageCli::report(const std::string& line) const { std::cout << name_ << ": " << line << std::endl; }

}  // namespace semloc
