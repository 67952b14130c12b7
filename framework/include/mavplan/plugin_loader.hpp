#pragma once
// Finds and opens plugin libraries. Unlike pluginlib/class_loader:
//  - no process-global registry: a PluginCatalog is an ordinary object;
//  - every object a plugin creates holds a reference to its library, so it can never outlive
//    it, whatever order the caller destroys things in;
//  - each failure has its own exception type and message (see errors.hpp).
#include <mavplan/errors.hpp>
#include <mavplan/plugin.hpp>

#include <memory>
#include <string>
#include <vector>

namespace mavplan {

// An open plugin library (dlopen handle + its manifest). Closed when the last reference goes.
class PluginLibrary {
 public:
  // Opens `path` and checks it. Throws PluginFileNotFoundError, PluginUndefinedSymbolError,
  // PluginOpenError, NotAPluginError, PluginVersionMismatchError, DuplicatePluginTypeError
  // (the same type twice in one library).
  static std::shared_ptr<const PluginLibrary> open(const std::string& path);

  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::string& path() const { return path_; }
  const PluginManifest& manifest() const { return *manifest_; }
  const mavplan_plugin_abi_info& abi() const { return *abi_; }

 private:
  PluginLibrary() = default;
  std::string path_;
  void* handle_ = nullptr;
  const mavplan_plugin_abi_info* abi_ = nullptr;
  const PluginManifest* manifest_ = nullptr;
};

using PluginLibraryPtr = std::shared_ptr<const PluginLibrary>;

// One offered type, with the library that keeps it valid.
struct PluginEntry {
  PluginLibraryPtr library;
  const PluginClass* cls = nullptr;  // points into library->manifest()
};

// A library in the search path that could not be loaded, kept for reporting.
struct PluginLoadFailure {
  std::string path;
  std::string error;
};

class PluginCatalog {
 public:
  // The search path: `config_dirs` first (from a config file's plugin_path), then the
  // directories in $MAVPLAN_PLUGIN_PATH (':'-separated), then the default directory
  // `<dir of libmavplan_framework.so>/mavplan/plugins` (the build tree's lib/ or the install
  // prefix's lib/). Missing directories are skipped.
  static std::vector<std::string> searchPath(const std::vector<std::string>& config_dirs = {});
  static std::string defaultPluginDir();

  // Opens every `*.so` in `search_path`. Like a shared-library search path, the first
  // directory holding a given file name wins, so a user can override a stock plugin library
  // by putting one of the same name earlier. A type offered by two different libraries is
  // ambiguous: DuplicatePluginTypeError naming both. Libraries that fail to open are recorded
  // in failures(), not thrown, so one broken file does not hide every other plugin.
  explicit PluginCatalog(const std::vector<std::string>& search_path);
  PluginCatalog() : PluginCatalog(searchPath()) {}

  // Adds one library explicitly; its errors are thrown.
  void add(const std::string& library_path);

  const std::vector<PluginEntry>& entries() const { return entries_; }
  const std::vector<PluginLoadFailure>& failures() const { return failures_; }
  const std::vector<std::string>& searchedDirectories() const { return search_path_; }

  // Throws UnknownPluginTypeError listing the known types of that kind (and any libraries
  // that failed to load, since the type may live in one of them).
  const PluginEntry& find(PluginKind kind, const std::string& type) const;
  std::vector<std::string> types(PluginKind kind) const;

 private:
  void addLibrary(const PluginLibraryPtr& library);
  std::vector<std::string> search_path_;
  std::vector<PluginEntry> entries_;
  std::vector<PluginLoadFailure> failures_;
};

// Makes `object` hold `library` until it is destroyed; the library's own deleter runs first.
template <class T>
std::shared_ptr<T> bindToLibrary(std::shared_ptr<T> object, PluginLibraryPtr library) {
  if (!object) return object;
  T* raw = object.get();
  return std::shared_ptr<T>(raw, [object = std::move(object), library = std::move(library)](T*) mutable {
    object.reset();   // runs code that lives in the library
    library.reset();  // may dlclose it
  });
}

// Creates objects from entries; each result keeps its library loaded.
std::shared_ptr<ompl::base::Planner> makePlanner(const PluginEntry& entry,
                                                 const std::shared_ptr<ompl::base::SpaceInformation>& si,
                                                 const PlanningContext& context);
StateSamplerAllocatorFn makeSamplerAllocator(const PluginEntry& entry, const ParamValues& params,
                                             const PlanningContext& context);
std::shared_ptr<ObstacleMap> makeMap(const PluginEntry& entry, const ParamValues& params);
std::shared_ptr<DroneInterface> makeDrone(const PluginEntry& entry, const ParamValues& params);

}  // namespace mavplan
