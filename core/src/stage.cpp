#include "semloc/stage.hpp"

#include <pcl/console/print.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <iostream>
#include <memory>

#include "semloc/error.hpp"

namespace semloc {

StageCli::StageCli(std::string name, std::string description)
    : name_(std::move(name)), app_(std::move(description), name_) {
  app_.set_version_flag("--version", std::string(SEMLOC_VERSION));
  app_.get_formatter()->column_width(34);
}

int& StageCli::threadsOption() {
  app_.add_option("--threads", threads_, "worker threads (0 = all cores); output does not depend on it")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  return threads_;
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
    if (lname == "help" || lname == "version" || lname == "threads") continue;
    auto res = o->results();
    if (o->get_type_size_max() == 0) {  // flag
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
  std::unique_ptr<tbb::global_control> gc;
  if (threads_ > 0)
    gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads_);
  std::cerr << name_ << ": semloc " << SEMLOC_VERSION << "\n";
  for (const CLI::Option* o : app_.get_options()) {
    if (o->get_lnames().empty()) continue;
    std::string lname = o->get_lnames().front();
    if (lname == "help" || lname == "version") continue;
    std::string value;
    if (o->get_type_size_max() == 0) {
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

void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) fn(i);
  });
}

}  // namespace semloc
