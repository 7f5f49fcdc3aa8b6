#include "semloc/stage.hpp"

#include <pcl/console/print.h>
#include <tbb/global_control.h>

#include <malloc.h>

#include <iostream>
#include <memory>

#include "semloc/error.hpp"
#include "semloc/progress.hpp"

namespace semloc {

namespace {
// CLI11 reads integers in base 0 ("050" is 40, "0x10" is 16): a number that
// reaches a path or a provenance record must mean what it says, so integers
// are plain decimals.
const CLI::Validator kDecimal(
    [](std::string& v) -> std::string {
      std::string digits = v;
      if (!digits.empty() && (digits[0] == '-' || digits[0] == '+')) digits.erase(0, 1);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        return "'" + v + "' is not a decimal integer";
      if (digits.size() > 1 && digits[0] == '0') return "'" + v + "' has a leading zero (write it without)";
      return {};
    },
    "DECIMAL", "decimal");
}  // namespace

StageCli::StageCli(std::string name, std::string description)
    : name_(std::move(name)), app_(std::move(description), name_) {
  app_.set_version_flag("--version", std::string(SEMLOC_VERSION));
  app_.get_formatter()->column_width(34);
}

const CLI::Validator& StageCli::decimal() { return kDecimal; }

int& StageCli::threadsOption() {
  app_.add_option("--threads", threads_, "worker threads (0 = all cores); output does not depend on it")
      ->check(kDecimal)
      ->check(CLI::NonNegativeNumber)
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

std::vector<std::string>& StageCli::paramOption(const std::string& flag, const std::string& help) {
  app_.add_option(flag, params_, help)->type_name("KEY=VALUE")->take_all();
  return params_;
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

int StageCli::run(int argc, char** argv, const std::function<void()>& body) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app_.exit(e);
  }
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
  } catch (const std::exception& e) {
    std::cerr << name_ << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

void StageCli::report(const std::string& line) const { std::cout << name_ << ": " << line << std::endl; }

}  // namespace semloc
