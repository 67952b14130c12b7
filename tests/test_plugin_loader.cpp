// The plugin loader against the libraries of tests/plugins, one loader case each: every
// failure has its own exception type and a message naming the file and the cause; search path
// order; and objects keeping their library loaded.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <ompl/base/Planner.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mavplan/errors.hpp>
#include <mavplan/params.hpp>
#include <mavplan/plugin_loader.hpp>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using mavplan::PluginCatalog;
using mavplan::PluginKind;
using mavplan::PluginLibrary;
using mavplan::test::messageOf;

const fs::path kPluginDir = MAVPLAN_TEST_PLUGIN_DIR;
const fs::path kGood = kPluginDir / "libtest_good.so";
const fs::path kNotAPlugin = kPluginDir / "libtest_not_a_plugin.so";
const fs::path kWrongAbi = kPluginDir / "libtest_wrong_abi.so";
const fs::path kWrongOmpl = kPluginDir / "libtest_wrong_ompl.so";
const fs::path kWrongCxx11Abi = kPluginDir / "libtest_wrong_cxx11_abi.so";
const fs::path kUndefinedSymbol = kPluginDir / "libtest_undefined_symbol.so";
const fs::path kDup1 = kPluginDir / "dup1";
const fs::path kDup2 = kPluginDir / "dup2";
const fs::path kDupInsideDir = kPluginDir / "dup_inside";
const fs::path kDupInside = kDupInsideDir / "libtest_duplicate_inside.so";

// An empty directory of this test's own under the test data directory.
fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(MAVPLAN_TEST_DATA_DIR) / "plugin_loader" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

fs::path copyInto(const fs::path& library, const fs::path& dir, const std::string& name = "") {
  const fs::path target = dir / (name.empty() ? library.filename().string() : name);
  fs::copy_file(library, target, fs::copy_options::overwrite_existing);
  return target;
}

// True when `path` is loaded in this process. A successful RTLD_NOLOAD open counts as a
// reference of its own, so it is closed again at once.
bool isLoaded(const fs::path& path) {
  void* handle = dlopen(path.c_str(), RTLD_LAZY | RTLD_NOLOAD);
  if (!handle) return false;
  dlclose(handle);
  return true;
}

// `number` appears in `text` as a number of its own, not as part of a longer one.
bool containsNumber(const std::string& text, unsigned number) {
  return std::regex_search(text, std::regex("(^|[^0-9])" + std::to_string(number) + "([^0-9]|$)"));
}

std::vector<std::string> failedFiles(const PluginCatalog& catalog) {
  std::vector<std::string> out;
  for (const auto& failure : catalog.failures()) out.push_back(fs::path(failure.path).filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string canonical(const std::string& path) { return fs::weakly_canonical(path).string(); }

// Sets an environment variable for one scope, restoring the previous value afterwards.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::shared_ptr<ompl::base::SpaceInformation> unitCube() {
  auto space = std::make_shared<ompl::base::RealVectorStateSpace>(3);
  space->setBounds(0.0, 1.0);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker([](const ompl::base::State*) { return true; });
  si->setup();
  return si;
}

// ---------------------------------------------------------------------------------------------
// PluginLibrary::open

TEST(PluginLibrary, OpensGoodLibrary) {
  auto library = PluginLibrary::open(kGood.string());
  EXPECT_EQ(canonical(library->path()), canonical(kGood.string()));
  EXPECT_EQ(library->manifest().library, "mavplan test plugin (good)");
  ASSERT_EQ(library->manifest().classes.size(), 2u);
  EXPECT_EQ(library->abi().abi_version, static_cast<std::uint32_t>(MAVPLAN_PLUGIN_ABI_VERSION));
  EXPECT_STREQ(library->abi().framework_version, MAVPLAN_VERSION_STRING);
  EXPECT_STREQ(library->abi().ompl_version, MAVPLAN_OMPL_VERSION_STRING);
  // Not OMPL_VERSION, which Debian ships empty.
  EXPECT_TRUE(std::regex_match(MAVPLAN_OMPL_VERSION_STRING, std::regex("[0-9]+\\.[0-9]+\\.[0-9]+")))
      << MAVPLAN_OMPL_VERSION_STRING;
  const auto& sampler = library->manifest().classes[0];
  EXPECT_EQ(sampler.kind, PluginKind::Sampler);
  EXPECT_EQ(sampler.type, "test::GoodSampler");
  EXPECT_EQ(sampler.params.size(), 4u);
  EXPECT_TRUE(sampler.make_sampler);
  const auto& planner = library->manifest().classes[1];
  EXPECT_EQ(planner.kind, PluginKind::Planner);
  EXPECT_EQ(planner.type, "test::GoodPlanner");
  EXPECT_TRUE(planner.make_planner);
}

// A bare file name is a file in the working directory, as for any other file argument (dlopen
// alone would search the system library path instead).
TEST(PluginLibrary, RelativePathIsRelativeToTheWorkingDirectory) {
  const fs::path old_cwd = fs::current_path();
  fs::current_path(kPluginDir);
  mavplan::PluginLibraryPtr library;
  std::string error;
  try {
    library = PluginLibrary::open(kGood.filename().string());
  } catch (const std::exception& e) {
    error = e.what();
  }
  fs::current_path(old_cwd);
  ASSERT_TRUE(library) << error;
  EXPECT_TRUE(fs::path(library->path()).is_absolute()) << library->path();
  EXPECT_EQ(canonical(library->path()), canonical(kGood.string()));
}

TEST(PluginLibrary, FileNotFound) {
  const fs::path missing = freshDir("not_found") / "libtest_missing.so";
  const std::string message =
      messageOf<mavplan::PluginFileNotFoundError>([&] { PluginLibrary::open(missing.string()); });
  EXPECT_CONTAINS(message, missing.string());
}

TEST(PluginLibrary, DirectoryIsNotALibraryFile) {
  const fs::path dir = freshDir("directory") / "libtest_dir.so";
  fs::create_directories(dir);
  const std::string message =
      messageOf<mavplan::PluginFileNotFoundError>([&] { PluginLibrary::open(dir.string()); });
  EXPECT_CONTAINS(message, dir.string());
}

TEST(PluginLibrary, NotAPlugin) {
  const std::string message =
      messageOf<mavplan::NotAPluginError>([] { PluginLibrary::open(kNotAPlugin.string()); });
  EXPECT_CONTAINS(message, kNotAPlugin.string());
  EXPECT_CONTAINS(message, "mavplan_plugin_abi");  // what is missing
}

TEST(PluginLibrary, UndefinedSymbolIsNamed) {
  const std::string message =
      messageOf<mavplan::PluginUndefinedSymbolError>([] { PluginLibrary::open(kUndefinedSymbol.string()); });
  EXPECT_CONTAINS(message, kUndefinedSymbol.string());
  EXPECT_CONTAINS(message, "mavplan_test_undefined_function");
}

TEST(PluginLibrary, FileThatIsNotElfCannotBeOpened) {
  const fs::path garbage = freshDir("garbage") / "libtest_garbage.so";
  std::ofstream(garbage) << "this is not a shared library\n";
  const std::string message =
      messageOf<mavplan::PluginOpenError>([&] { PluginLibrary::open(garbage.string()); });
  EXPECT_CONTAINS(message, garbage.string());
}

// The manifest function of the version-mismatch libraries aborts: reaching it fails the test.
TEST(PluginLibrary, AbiMismatchNamesBothVersions) {
  const std::string message =
      messageOf<mavplan::PluginVersionMismatchError>([] { PluginLibrary::open(kWrongAbi.string()); });
  EXPECT_CONTAINS(message, kWrongAbi.string());
  EXPECT_TRUE(containsNumber(message, MAVPLAN_PLUGIN_ABI_VERSION + 100)) << message;
  EXPECT_TRUE(containsNumber(message, MAVPLAN_PLUGIN_ABI_VERSION)) << message;
}

TEST(PluginLibrary, OmplMismatchNamesBothVersions) {
  const std::string message =
      messageOf<mavplan::PluginVersionMismatchError>([] { PluginLibrary::open(kWrongOmpl.string()); });
  EXPECT_CONTAINS(message, kWrongOmpl.string());
  EXPECT_CONTAINS(message, "0.0.1");
  EXPECT_CONTAINS(message, MAVPLAN_OMPL_VERSION_STRING);
}

TEST(PluginLibrary, Cxx11AbiMismatch) {
  const std::string message =
      messageOf<mavplan::PluginVersionMismatchError>([] { PluginLibrary::open(kWrongCxx11Abi.string()); });
  EXPECT_CONTAINS(message, kWrongCxx11Abi.string());
  EXPECT_CONTAINS(message, "_GLIBCXX_USE_CXX11_ABI");
}

TEST(PluginLibrary, DuplicateTypeInsideOneLibrary) {
  const std::string message =
      messageOf<mavplan::DuplicatePluginTypeError>([] { PluginLibrary::open(kDupInside.string()); });
  EXPECT_CONTAINS(message, kDupInside.string());
  EXPECT_CONTAINS(message, "test::DupInside");
}

TEST(PluginLibrary, FailedOpenDoesNotLeaveTheLibraryLoaded) {
  const fs::path dir = freshDir("failed_open_unloads");
  const fs::path wrong_abi = copyInto(kWrongAbi, dir);
  const fs::path dup_inside = copyInto(kDupInside, dir);
  EXPECT_THROW(PluginLibrary::open(wrong_abi.string()), mavplan::PluginVersionMismatchError);
  EXPECT_THROW(PluginLibrary::open(dup_inside.string()), mavplan::DuplicatePluginTypeError);
  EXPECT_FALSE(isLoaded(wrong_abi));
  EXPECT_FALSE(isLoaded(dup_inside));
}

// Every loader error is a PluginError, so callers can catch them all at once.
TEST(PluginLibrary, ErrorsShareABaseClass) {
  for (const fs::path& path : {kNotAPlugin, kWrongAbi, kWrongOmpl, kUndefinedSymbol, kDupInside,
                               kPluginDir / "libtest_missing.so"}) {
    SCOPED_TRACE(path.string());
    EXPECT_THROW(PluginLibrary::open(path.string()), mavplan::PluginError);
  }
}

// ---------------------------------------------------------------------------------------------
// PluginCatalog

TEST(PluginCatalog, DuplicateTypeAcrossLibrariesNamesBoth) {
  const std::string message = messageOf<mavplan::DuplicatePluginTypeError>([] {
    PluginCatalog({kDup1.string(), kDup2.string()});
  });
  EXPECT_CONTAINS(message, "test::DupSampler");
  EXPECT_CONTAINS(message, (kDup1 / "libtest_duplicate_a.so").string());
  EXPECT_CONTAINS(message, (kDup2 / "libtest_duplicate_b.so").string());
}

TEST(PluginCatalog, DuplicateTypeThroughAddNamesBoth) {
  PluginCatalog catalog({kDup1.string()});
  const fs::path b = kDup2 / "libtest_duplicate_b.so";
  const std::string message = messageOf<mavplan::DuplicatePluginTypeError>([&] { catalog.add(b.string()); });
  EXPECT_CONTAINS(message, "test::DupSampler");
  EXPECT_CONTAINS(message, (kDup1 / "libtest_duplicate_a.so").string());
  EXPECT_CONTAINS(message, b.string());
  // The refused library added nothing, not even its types that were not duplicates.
  EXPECT_EQ(catalog.types(PluginKind::Sampler),
            (std::vector<std::string>{"test::DupSampler", "test::OnlyInA"}));
}

TEST(PluginCatalog, AddThrowsTheLibrarysOwnError) {
  PluginCatalog catalog(std::vector<std::string>{});
  EXPECT_THROW(catalog.add(kWrongAbi.string()), mavplan::PluginVersionMismatchError);
  EXPECT_THROW(catalog.add(kNotAPlugin.string()), mavplan::NotAPluginError);
  EXPECT_TRUE(catalog.entries().empty());
  catalog.add(kGood.string());
  EXPECT_EQ(catalog.types(PluginKind::Planner), std::vector<std::string>{"test::GoodPlanner"});
}

TEST(PluginCatalog, BadLibrariesAreRecordedAndGoodOnesStillOffered) {
  PluginCatalog catalog({kPluginDir.string()});
  EXPECT_EQ(catalog.types(PluginKind::Sampler), std::vector<std::string>{"test::GoodSampler"});
  EXPECT_EQ(catalog.types(PluginKind::Planner), std::vector<std::string>{"test::GoodPlanner"});
  EXPECT_TRUE(catalog.types(PluginKind::Map).empty());
  EXPECT_EQ(failedFiles(catalog),
            (std::vector<std::string>{"libtest_not_a_plugin.so", "libtest_undefined_symbol.so",
                                      "libtest_wrong_abi.so", "libtest_wrong_cxx11_abi.so",
                                      "libtest_wrong_ompl.so"}));
  for (const auto& failure : catalog.failures()) {
    EXPECT_NE(failure.error.find(failure.path), std::string::npos) << failure.error;
  }
  // Subdirectories are not searched.
  for (const auto& entry : catalog.entries())
    EXPECT_EQ(canonical(fs::path(entry.library->path()).parent_path().string()),
              canonical(kPluginDir.string()));
}

TEST(PluginCatalog, LibraryWithInternalDuplicateIsRecordedNotThrown) {
  // A broken library in the search path must not hide the other plugins (plugin_loader.hpp).
  const fs::path dir = freshDir("internal_duplicate");
  copyInto(kGood, dir);
  copyInto(kDupInside, dir);
  std::optional<PluginCatalog> catalog;
  ASSERT_NO_THROW(catalog.emplace(std::vector<std::string>{dir.string()}));
  EXPECT_EQ(failedFiles(*catalog), std::vector<std::string>{"libtest_duplicate_inside.so"});
  EXPECT_EQ(catalog->types(PluginKind::Sampler), std::vector<std::string>{"test::GoodSampler"});
}

TEST(PluginCatalog, OnlySharedLibrariesAreOpened) {
  const fs::path dir = freshDir("only_so");
  copyInto(kGood, dir);
  std::ofstream(dir / "README.txt") << "not a library\n";
  copyInto(kWrongAbi, dir, "libtest_wrong_abi.so.disabled");
  PluginCatalog catalog({dir.string()});
  EXPECT_TRUE(catalog.failures().empty());
  EXPECT_EQ(catalog.entries().size(), 2u);
}

TEST(PluginCatalog, MissingDirectoriesAreSkipped) {
  const fs::path dir = freshDir("missing_dirs");
  copyInto(kGood, dir);
  PluginCatalog catalog({(dir / "does_not_exist").string(), dir.string(), "/nonexistent/mavplan"});
  EXPECT_TRUE(catalog.failures().empty());
  EXPECT_EQ(catalog.types(PluginKind::Sampler), std::vector<std::string>{"test::GoodSampler"});
}

TEST(PluginCatalog, FirstDirectoryWinsForTheSameFileName) {
  const fs::path first = freshDir("first_wins_a");
  const fs::path second = freshDir("first_wins_b");
  copyInto(kGood, first);
  copyInto(kGood, second);
  PluginCatalog catalog({first.string(), second.string()});  // no DuplicatePluginTypeError
  EXPECT_TRUE(catalog.failures().empty());
  EXPECT_EQ(catalog.entries().size(), 2u);
  const auto& entry = catalog.find(PluginKind::Sampler, "test::GoodSampler");
  EXPECT_EQ(canonical(entry.library->path()), canonical((first / kGood.filename()).string()));
  EXPECT_FALSE(isLoaded(second / kGood.filename()));  // never even opened

  PluginCatalog reversed({second.string(), first.string()});
  EXPECT_EQ(canonical(reversed.find(PluginKind::Sampler, "test::GoodSampler").library->path()),
            canonical((second / kGood.filename()).string()));
}

TEST(PluginCatalog, UnknownTypeListsKnownTypesAndFailures) {
  PluginCatalog catalog({kPluginDir.string()});
  const std::string message = messageOf<mavplan::UnknownPluginTypeError>(
      [&] { catalog.find(PluginKind::Sampler, "test::NoSuchSampler"); });
  EXPECT_CONTAINS(message, "test::NoSuchSampler");
  EXPECT_CONTAINS(message, "test::GoodSampler");
  EXPECT_EQ(message.find("test::GoodPlanner"), std::string::npos)
      << "lists types of another kind: " << message;
  // The type may live in a library that failed to load: those are named too.
  EXPECT_CONTAINS(message, kWrongAbi.filename().string());

  const std::string planner_message = messageOf<mavplan::UnknownPluginTypeError>(
      [&] { catalog.find(PluginKind::Planner, "test::NoSuchPlanner"); });
  EXPECT_CONTAINS(planner_message, "test::GoodPlanner");
}

TEST(PluginCatalog, TypeOfAnotherKindIsUnknown) {
  PluginCatalog catalog({kPluginDir.string()});
  const std::string message = messageOf<mavplan::UnknownPluginTypeError>(
      [&] { catalog.find(PluginKind::Planner, "test::GoodSampler"); });
  EXPECT_CONTAINS(message, "test::GoodSampler");
  EXPECT_CONTAINS(message, "sampler");
}

TEST(PluginCatalog, UnknownTypeInEmptyCatalogNamesTheSearchedDirectories) {
  const fs::path dir = freshDir("empty");
  PluginCatalog catalog({dir.string()});
  EXPECT_TRUE(catalog.entries().empty());
  EXPECT_EQ(catalog.searchedDirectories(), std::vector<std::string>{dir.string()});
  const std::string message = messageOf<mavplan::UnknownPluginTypeError>(
      [&] { catalog.find(PluginKind::Sampler, "test::GoodSampler"); });
  EXPECT_CONTAINS(message, dir.string());
}

TEST(PluginCatalog, SearchPathOrder) {
  const fs::path config1 = freshDir("order_config1");
  const fs::path config2 = freshDir("order_config2");
  const fs::path env1 = freshDir("order_env1");
  const fs::path env2 = freshDir("order_env2");
  ScopedEnv env("MAVPLAN_PLUGIN_PATH", env1.string() + "::" + env2.string() + ":");
  const std::vector<std::string> path = PluginCatalog::searchPath({config1.string(), config2.string()});
  ASSERT_GE(path.size(), 4u);
  EXPECT_EQ(path[0], config1.string());
  EXPECT_EQ(path[1], config2.string());
  EXPECT_EQ(path[2], env1.string());
  EXPECT_EQ(path[3], env2.string());
  for (const auto& dir : path) EXPECT_FALSE(dir.empty());
  const std::string fallback = PluginCatalog::defaultPluginDir();
  EXPECT_EQ(canonical(fallback),
            canonical((fs::path(MAVPLAN_BINARY_DIR) / "lib" / "mavplan" / "plugins").string()));
  if (path.size() > 4) {
    ASSERT_EQ(path.size(), 5u);
    EXPECT_EQ(path[4], fallback);
  }
}

TEST(PluginCatalog, SearchPathWithoutEnvironment) {
  const fs::path config = freshDir("no_env_config");
  ScopedEnv env("MAVPLAN_PLUGIN_PATH", "");
  const std::vector<std::string> path = PluginCatalog::searchPath({config.string()});
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path[0], config.string());
  EXPECT_LE(path.size(), 2u);
}

// A config directory shadows $MAVPLAN_PLUGIN_PATH, whose entries shadow later ones in turn. The
// shadowed copies are broken libraries: opening them would show up in failures().
TEST(PluginCatalog, EarlierSearchPathEntriesShadowLaterOnes) {
  const fs::path config = freshDir("shadow_config");
  const fs::path env1 = freshDir("shadow_env1");
  const fs::path env2 = freshDir("shadow_env2");
  copyInto(kGood, config, "libtest_shadow.so");
  copyInto(kWrongAbi, env1, "libtest_shadow.so");
  copyInto(kNotAPlugin, env2, "libtest_shadow.so");
  ScopedEnv env("MAVPLAN_PLUGIN_PATH", env1.string() + ":" + env2.string());
  // Only failures from this test's directories (the default directory may hold real plugins).
  auto ours = [&](const PluginCatalog& catalog) {
    std::vector<std::string> out;
    for (const auto& failure : catalog.failures())
      if (failure.path.find("/plugin_loader/shadow_") != std::string::npos) out.push_back(failure.path);
    return out;
  };
  {
    PluginCatalog catalog(PluginCatalog::searchPath({config.string()}));
    EXPECT_TRUE(ours(catalog).empty());
    EXPECT_EQ(canonical(catalog.find(PluginKind::Sampler, "test::GoodSampler").library->path()),
              canonical((config / "libtest_shadow.so").string()));
  }
  {
    PluginCatalog catalog(PluginCatalog::searchPath());
    const std::vector<std::string> failures = ours(catalog);
    ASSERT_EQ(failures.size(), 1u);
    EXPECT_EQ(canonical(failures[0]), canonical((env1 / "libtest_shadow.so").string()));
  }
}

// ---------------------------------------------------------------------------------------------
// Object lifetime

TEST(PluginLifetime, PlannerKeepsItsLibraryLoaded) {
  const fs::path dir = freshDir("lifetime_planner");
  const fs::path library = copyInto(kGood, dir);
  ASSERT_FALSE(isLoaded(library));
  auto si = unitCube();
  std::shared_ptr<ompl::base::Planner> planner;
  {
    PluginCatalog catalog({dir.string()});
    ASSERT_TRUE(isLoaded(library));
    planner = mavplan::makePlanner(catalog.find(PluginKind::Planner, "test::GoodPlanner"), si, {});
  }
  ASSERT_TRUE(planner);
  EXPECT_TRUE(isLoaded(library));
  EXPECT_EQ(planner->getName(), "GoodPlanner");

  // The planner's code lives in the library: run it with no catalog left.
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<ompl::base::RealVectorStateSpace> start(si->getStateSpace()),
      goal(si->getStateSpace());
  start[0] = start[1] = start[2] = 0.1;
  goal[0] = goal[1] = goal[2] = 0.9;
  pdef->setStartAndGoalStates(start, goal);
  planner->setProblemDefinition(pdef);
  planner->setup();
  EXPECT_TRUE(planner->solve(ompl::base::exactSolnPlannerTerminationCondition(pdef)));
  EXPECT_TRUE(pdef->hasExactSolution());

  EXPECT_TRUE(isLoaded(library));
  planner.reset();
  pdef.reset();
  EXPECT_FALSE(isLoaded(library));
}

TEST(PluginLifetime, SamplerAllocatorAndSamplersKeepTheirLibraryLoaded) {
  const fs::path dir = freshDir("lifetime_sampler");
  const fs::path library = copyInto(kGood, dir);
  ASSERT_FALSE(isLoaded(library));
  auto si = unitCube();
  mavplan::StateSamplerAllocatorFn allocator;
  {
    PluginCatalog catalog({dir.string()});
    const auto& entry = catalog.find(PluginKind::Sampler, "test::GoodSampler");
    mavplan::ParamValues params = mavplan::defaultParamValues(entry.cls->params);
    params.set("mode", std::string("gaussian"));
    allocator = mavplan::makeSamplerAllocator(entry, params, {});
  }
  ASSERT_TRUE(allocator);
  EXPECT_TRUE(isLoaded(library));

  std::shared_ptr<ompl::base::StateSampler> sampler = allocator(si->getStateSpace().get());
  ASSERT_TRUE(sampler);
  allocator = nullptr;
  EXPECT_TRUE(isLoaded(library));  // the sampler alone still needs its code

  ompl::base::State* state = si->allocState();
  for (int i = 0; i < 100; ++i) {
    sampler->sampleUniform(state);
    EXPECT_TRUE(si->satisfiesBounds(state));
  }
  si->freeState(state);

  sampler.reset();
  EXPECT_FALSE(isLoaded(library));
}

TEST(PluginLifetime, EntryKeepsItsLibraryLoaded) {
  const fs::path dir = freshDir("lifetime_entry");
  const fs::path library = copyInto(kGood, dir);
  std::optional<mavplan::PluginEntry> entry;
  {
    PluginCatalog catalog({dir.string()});
    entry = catalog.find(PluginKind::Planner, "test::GoodPlanner");
  }
  EXPECT_TRUE(isLoaded(library));
  EXPECT_EQ(entry->cls->type, "test::GoodPlanner");  // still valid memory
  entry.reset();
  EXPECT_FALSE(isLoaded(library));
}

TEST(PluginLifetime, FactoriesRefuseEntriesOfAnotherKind) {
  PluginCatalog catalog({kPluginDir.string()});
  const auto& sampler = catalog.find(PluginKind::Sampler, "test::GoodSampler");
  const auto& planner = catalog.find(PluginKind::Planner, "test::GoodPlanner");
  EXPECT_THROW(mavplan::makePlanner(sampler, unitCube(), {}), mavplan::PluginError);
  EXPECT_THROW(mavplan::makeSamplerAllocator(planner, {}, {}), mavplan::PluginError);
  EXPECT_THROW(mavplan::makeMap(planner, {}), mavplan::PluginError);
  EXPECT_THROW(mavplan::makeDrone(planner, {}), mavplan::PluginError);
}

}  // namespace
