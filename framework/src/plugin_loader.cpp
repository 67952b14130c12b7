#include <mavplan/plugin_loader.hpp>

#include "elf_check.hpp"

#include <mavplan/drone.hpp>
#include <mavplan/errors.hpp>  // joinList
#include <mavplan/map.hpp>

#include <ompl/base/Planner.h>
#include <ompl/base/StateSampler.h>

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>

namespace mavplan {

namespace fs = std::filesystem;

namespace {

constexpr const char* kAbiSymbol = "mavplan_plugin_abi";
constexpr const char* kManifestSymbol = "mavplan_plugin_manifest";

// Closes a handle unless released: keeps every early-return path of open() leak-free.
struct HandleGuard {
  void* handle;
  ~HandleGuard() {
    if (handle) dlclose(handle);
  }
};

std::string versionText(std::uint32_t abi, const char* framework) {
  return "plugin ABI " + std::to_string(abi) + " (mavplan " + (framework ? framework : "?") + ")";
}

}  // namespace

std::shared_ptr<const PluginLibrary> PluginLibrary::open(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw PluginFileNotFoundError("plugin library '" + path + "' not found");
  if (!fs::is_regular_file(path, ec))
    throw PluginFileNotFoundError("plugin library '" + path + "' is not a regular file");
  // Before dlopen: a truncated library would be mapped past its end and crash on first touch.
  if (const std::string why = detail::elfProblem(path); !why.empty())
    throw PluginOpenError("plugin library '" + path + "' cannot be opened: it " + why);

  dlerror();
  // RTLD_NOW: an unresolved symbol fails here with its name, not later with a crash mid-flight.
  // RTLD_LOCAL: plugins cannot see or clash with each other's symbols.
  // An absolute path: dlopen() would search the library path, not the working directory, for a bare file
  // name.
  void* handle = dlopen(fs::absolute(path).c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    const std::string detail = err ? err : "unknown dlopen error";
    if (detail.find("undefined symbol") != std::string::npos)
      throw PluginUndefinedSymbolError("plugin library '" + path + "' has an undefined symbol: " + detail +
                                       " (was it built against another version of mavplan or OMPL, or is a "
                                       "library missing from its link line?)");
    throw PluginOpenError("plugin library '" + path + "' cannot be opened: " + detail);
  }
  HandleGuard guard{handle};

  using AbiFn = const mavplan_plugin_abi_info* (*)();
  auto abi_fn = reinterpret_cast<AbiFn>(dlsym(handle, kAbiSymbol));
  if (!abi_fn)
    throw NotAPluginError("'" + path + "' is not a mavplan plugin: it does not export '" + kAbiSymbol +
                          "' (a plugin declares itself with MAVPLAN_DECLARE_PLUGIN)");
  const mavplan_plugin_abi_info* abi = abi_fn();
  if (!abi)
    throw NotAPluginError("'" + path + "' is not a mavplan plugin: " + kAbiSymbol + "() returned null");

  const std::string ours = versionText(MAVPLAN_PLUGIN_ABI_VERSION, MAVPLAN_VERSION_STRING);
  if (abi->abi_version != MAVPLAN_PLUGIN_ABI_VERSION)
    throw PluginVersionMismatchError("plugin library '" + path + "' was built for " +
                                     versionText(abi->abi_version, abi->framework_version) +
                                     ", but this program uses " + ours + "; rebuild the plugin against it");
  const std::string plugin_ompl = abi->ompl_version ? abi->ompl_version : "?";
  if (plugin_ompl != MAVPLAN_OMPL_VERSION_STRING)
    throw PluginVersionMismatchError("plugin library '" + path + "' was built against OMPL " + plugin_ompl +
                                     ", but this program uses OMPL " + MAVPLAN_OMPL_VERSION_STRING +
                                     "; rebuild the plugin against it");
  if (abi->cxx11_abi != _GLIBCXX_USE_CXX11_ABI)
    throw PluginVersionMismatchError("plugin library '" + path + "' was built with _GLIBCXX_USE_CXX11_ABI=" +
                                     std::to_string(abi->cxx11_abi) + ", but this program uses " +
                                     std::to_string(_GLIBCXX_USE_CXX11_ABI));

  using ManifestFn = const PluginManifest* (*)();
  auto manifest_fn = reinterpret_cast<ManifestFn>(dlsym(handle, kManifestSymbol));
  if (!manifest_fn)
    throw NotAPluginError("'" + path + "' is not a mavplan plugin: it exports '" + kAbiSymbol +
                          "' but not '" + kManifestSymbol + "'");
  const PluginManifest* manifest = manifest_fn();
  if (!manifest) throw NotAPluginError("'" + path + "': " + kManifestSymbol + "() returned null");

  std::set<std::string> seen;
  for (const auto& cls : manifest->classes) {
    if (cls.type.empty()) throw NotAPluginError("'" + path + "' offers a class with an empty type name");
    if (!seen.insert(cls.type).second)
      throw DuplicatePluginTypeError("plugin library '" + path + "' offers type '" + cls.type + "' twice");
    const bool has_factory = (cls.kind == PluginKind::Planner && cls.make_planner) ||
                             (cls.kind == PluginKind::Sampler && cls.make_sampler) ||
                             (cls.kind == PluginKind::Map && cls.make_map) ||
                             (cls.kind == PluginKind::Drone && cls.make_drone);
    if (!has_factory)
      throw NotAPluginError("'" + path + "': type '" + cls.type + "' declares kind " + toString(cls.kind) +
                            " but no factory for it");
  }

  std::shared_ptr<PluginLibrary> library(new PluginLibrary());
  library->path_ = fs::absolute(path).lexically_normal().string();
  library->handle_ = handle;
  library->abi_ = abi;
  library->manifest_ = manifest;
  guard.handle = nullptr;
  return library;
}

PluginLibrary::~PluginLibrary() {
  if (handle_) dlclose(handle_);
}

std::string PluginCatalog::defaultPluginDir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&PluginCatalog::defaultPluginDir), &info) && info.dli_fname) {
    std::error_code ec;
    fs::path lib = fs::canonical(info.dli_fname, ec);
    if (!ec) return (lib.parent_path() / "mavplan" / "plugins").string();
  }
  return "";
}

std::vector<std::string> PluginCatalog::searchPath(const std::vector<std::string>& config_dirs) {
  std::vector<std::string> dirs(config_dirs);
  if (const char* env = std::getenv("MAVPLAN_PLUGIN_PATH")) {
    std::string value(env);
    std::size_t start = 0;
    while (start <= value.size()) {
      const std::size_t end = std::min(value.find(':', start), value.size());
      if (end > start) dirs.push_back(value.substr(start, end - start));
      start = end + 1;
    }
  }
  const std::string fallback = defaultPluginDir();
  if (!fallback.empty()) dirs.push_back(fallback);
  return dirs;
}

PluginCatalog::PluginCatalog(const std::vector<std::string>& search_path) : search_path_(search_path) {
  std::set<std::string> file_names;
  std::set<std::string> real_paths;
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& item : fs::directory_iterator(dir, ec))
      if (item.path().extension() == ".so") files.push_back(item.path());
    std::sort(files.begin(), files.end());  // deterministic order, whatever the file system does
    for (const auto& file : files) {
      if (!file_names.insert(file.filename().string()).second) continue;  // first directory wins
      const std::string real = fs::canonical(file, ec).string();
      if (!real_paths.insert(ec ? file.string() : real).second) continue;
      PluginLibraryPtr library;
      try {
        library = PluginLibrary::open(file.string());
      } catch (const PluginError& e) {
        failures_.push_back({file.string(), e.what()});  // a broken file must not hide the others
        continue;
      }
      addLibrary(library);  // a type offered twice is ambiguous: thrown, never silently resolved
    }
  }
}

void PluginCatalog::add(const std::string& library_path) { addLibrary(PluginLibrary::open(library_path)); }

void PluginCatalog::addLibrary(const PluginLibraryPtr& library) {
  for (const auto& cls : library->manifest().classes) {
    for (const auto& entry : entries_) {
      if (entry.cls->type == cls.type)
        throw DuplicatePluginTypeError("plugin type '" + cls.type + "' is offered by both '" +
                                       entry.library->path() + "' and '" + library->path() +
                                       "'; remove one of them from the plugin search path");
    }
  }
  for (const auto& cls : library->manifest().classes) entries_.push_back(PluginEntry{library, &cls});
}

std::vector<std::string> PluginCatalog::types(PluginKind kind) const {
  std::vector<std::string> out;
  for (const auto& entry : entries_)
    if (entry.cls->kind == kind) out.push_back(entry.cls->type);
  std::sort(out.begin(), out.end());
  return out;
}

const PluginEntry& PluginCatalog::find(PluginKind kind, const std::string& type) const {
  for (const auto& entry : entries_)
    if (entry.cls->type == type) {
      if (entry.cls->kind == kind) return entry;
      throw UnknownPluginTypeError("plugin type '" + type + "' is a " + toString(entry.cls->kind) +
                                   " (from '" + entry.library->path() + "'), not a " + toString(kind));
    }
  std::string message = std::string("unknown ") + toString(kind) + " type '" + type + "'; known " +
                        toString(kind) + " types: " + joinList(types(kind));
  if (entries_.empty()) message += "; no plugins were found in: " + joinList(search_path_);
  for (const auto& failure : failures_) message += "; could not load " + failure.error;
  throw UnknownPluginTypeError(message);
}

namespace {

void requireKind(const PluginEntry& entry, PluginKind kind) {
  if (!entry.cls || entry.cls->kind != kind)
    throw UnknownPluginTypeError(std::string("plugin type '") + (entry.cls ? entry.cls->type : "?") +
                                 "' is not a " + toString(kind));
}

// The allocator keeps the library loaded; members are destroyed in reverse order, so the
// plugin's own allocator (whose code lives in the library) goes before the library.
struct LibraryBoundAllocator {
  PluginLibraryPtr library;
  StateSamplerAllocatorFn inner;
  std::shared_ptr<ompl::base::StateSampler> operator()(const ompl::base::StateSpace* space) const {
    return bindToLibrary(inner(space), library);
  }
};

}  // namespace

std::shared_ptr<ompl::base::Planner> makePlanner(const PluginEntry& entry,
                                                 const std::shared_ptr<ompl::base::SpaceInformation>& si,
                                                 const PlanningContext& context) {
  requireKind(entry, PluginKind::Planner);
  return bindToLibrary(entry.cls->make_planner(si, context), entry.library);
}

StateSamplerAllocatorFn makeSamplerAllocator(const PluginEntry& entry, const ParamValues& params,
                                             const PlanningContext& context) {
  requireKind(entry, PluginKind::Sampler);
  StateSamplerAllocatorFn inner = entry.cls->make_sampler(params, context);
  if (!inner) throw PluginError("sampler plugin '" + entry.cls->type + "' returned an empty allocator");
  return LibraryBoundAllocator{entry.library, std::move(inner)};
}

namespace {

// Snapshots run code of the map's library (their virtual methods and destructor), and a
// planner may hold one after the map is gone. Binding every snapshot to the library, like the
// map itself, keeps the library loaded until the last snapshot is released.
class LibraryBoundMap final : public ObstacleMap {
 public:
  LibraryBoundMap(std::unique_ptr<ObstacleMap> map, PluginLibraryPtr library)
      : map_(std::move(map)), library_(std::move(library)) {}
  ~LibraryBoundMap() override { map_.reset(); }  // before library_ may be released
  void insert(const PointCloud& cloud_world, const Pose& sensor_pose) override {
    map_->insert(cloud_world, sensor_pose);
  }
  ObstacleQueryPtr snapshot() const override { return bindToLibrary(map_->snapshot(), library_); }

 private:
  std::unique_ptr<ObstacleMap> map_;
  PluginLibraryPtr library_;
};

}  // namespace

std::shared_ptr<ObstacleMap> makeMap(const PluginEntry& entry, const ParamValues& params) {
  requireKind(entry, PluginKind::Map);
  std::unique_ptr<ObstacleMap> map = entry.cls->make_map(params);
  if (!map) throw PluginError("plugin type '" + entry.cls->type + "' returned no map");
  return std::make_shared<LibraryBoundMap>(std::move(map), entry.library);
}

std::shared_ptr<DroneInterface> makeDrone(const PluginEntry& entry, const ParamValues& params) {
  requireKind(entry, PluginKind::Drone);
  return bindToLibrary(std::shared_ptr<DroneInterface>(entry.cls->make_drone(params)), entry.library);
}

}  // namespace mavplan
