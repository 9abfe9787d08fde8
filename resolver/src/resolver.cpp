#include "wbe/resolver/resolver.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#ifndef WBE_SOURCE_DIR
#error "WBE_SOURCE_DIR must be defined (resolver/CMakeLists.txt passes it to wbe_resolver)"
#endif

namespace wbe::resolver {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kRobotsSubdir = "share/iCub/robots";
constexpr std::string_view kLocalPrefix = ".deps/icub-models";
constexpr std::string_view kModelFile = "model.urdf";
constexpr std::string_view kIcubModelsPin = "icub-models==3.2.0";
constexpr std::string_view kSystemOrigin = "system";

/// One place in the search order, with where it came from (for error messages).
struct SearchPlace {
  fs::path dir;
  std::string origin;
};

std::string GetEnv(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? std::string() : std::string(value);
}

std::vector<std::string> SplitColonList(const std::string& list) {
  std::vector<std::string> parts;
  std::string::size_type start = 0;
  while (start <= list.size()) {
    const auto end = std::min(list.find(':', start), list.size());
    if (end > start) {
      parts.push_back(list.substr(start, end - start));
    }
    start = end + 1;
  }
  return parts;
}

/// The directory holding the running executable, or empty when /proc/self/exe is unreadable.
fs::path ExecutableDirectory() {
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (error || exe.empty()) {
    return {};
  }
  return exe.parent_path();
}

/// A normalised spelling of `dir`, used only to drop duplicates from the search order.
fs::path Normalised(const fs::path& dir) {
  std::error_code error;
  fs::path canonical = fs::weakly_canonical(dir, error);
  return error ? dir.lexically_normal() : canonical;
}

std::vector<SearchPlace> SearchPlaces() {
  std::vector<SearchPlace> places;
  std::set<fs::path> seen;
  const auto add = [&](const fs::path& dir, std::string origin) {
    if (seen.insert(Normalised(dir)).second) {
      places.push_back({dir, std::move(origin)});
    }
  };

  for (const std::string& dir : SplitColonList(GetEnv("WBE_ROBOTS_PATH"))) {
    add(fs::path(dir), "$WBE_ROBOTS_PATH");
  }
  add(fs::path(WBE_SOURCE_DIR) / kLocalPrefix / kRobotsSubdir, "project-local (source tree)");
  if (const fs::path exe_dir = ExecutableDirectory(); !exe_dir.empty()) {
    add((exe_dir / ".." / kLocalPrefix / kRobotsSubdir).lexically_normal(),
        "project-local (beside the executable)");
  }
  if (const std::string conda = GetEnv("CONDA_PREFIX"); !conda.empty()) {
    add(fs::path(conda) / kRobotsSubdir, "$CONDA_PREFIX");
  }
  add(fs::path("/usr/local") / kRobotsSubdir, std::string(kSystemOrigin));
  add(fs::path("/usr") / kRobotsSubdir, std::string(kSystemOrigin));
  return places;
}

bool IsRegularFile(const fs::path& path) {
  std::error_code error;
  return fs::is_regular_file(path, error);
}

bool IsDirectory(const fs::path& path) {
  std::error_code error;
  return fs::is_directory(path, error);
}

/// The robots a directory holds: its subdirectories that contain model.urdf.
std::vector<std::string> RobotsIn(const fs::path& dir) {
  std::vector<std::string> robots;
  std::error_code error;
  fs::directory_iterator it(dir, error);
  if (error) {
    return robots;
  }
  for (const fs::directory_entry& entry : it) {
    if (IsRegularFile(entry.path() / kModelFile)) {
      robots.push_back(entry.path().filename().string());
    }
  }
  std::sort(robots.begin(), robots.end());
  return robots;
}

std::string Lowercase(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

void AppendInstallHelp(std::ostringstream& message) {
  message << "To install the official iCub models: run scripts/setup.sh in the wbe source tree,\n"
          << "  or: python3 -m pip install --target " << WBE_SOURCE_DIR << "/" << kLocalPrefix
          << " " << kIcubModelsPin << "\n"
          << "  or set WBE_ROBOTS_PATH to directories (separated by ':') holding "
          << "<robot>/model.urdf.";
}

bool LooksLikePath(const std::string& value) {
  return IsRegularFile(value) || value.find('/') != std::string::npos ||
         (value.size() >= 5 && value.compare(value.size() - 5, 5, ".urdf") == 0);
}

fs::path ResolvePath(const std::string& value) {
  const fs::path path(value);
  if (IsRegularFile(path)) {
    std::error_code error;
    fs::path absolute = fs::absolute(path, error);
    return error ? path : absolute;
  }
  std::ostringstream message;
  message << "robot model file '" << value << "' ";
  if (IsDirectory(path)) {
    message << "is a directory, not a URDF file";
    if (IsRegularFile(path / kModelFile)) {
      message << " (did you mean '" << (path / kModelFile).string() << "'?)";
    }
  } else {
    message << "does not exist";
  }
  message << ". The value was read as a path because it "
          << (value.find('/') != std::string::npos ? "contains '/'" : "ends in '.urdf'")
          << "; give a bare robot name (e.g. iCubGenova04) to search the robot directories.";
  throw std::runtime_error(message.str());
}

}  // namespace

std::vector<std::filesystem::path> RobotSearchDirectories() {
  std::vector<fs::path> dirs;
  for (SearchPlace& place : SearchPlaces()) {
    dirs.push_back(std::move(place.dir));
  }
  return dirs;
}

std::filesystem::path ResolveRobotModel(const std::string& robot_or_path) {
  if (robot_or_path.empty()) {
    std::ostringstream message;
    message << "no robot given: name a robot (e.g. iCubGenova04) or a URDF file.\n";
    AppendInstallHelp(message);
    throw std::runtime_error(message.str());
  }
  if (LooksLikePath(robot_or_path)) {
    return ResolvePath(robot_or_path);
  }
  const std::string& robot = robot_or_path;
  if (robot == "." || robot == "..") {
    throw std::runtime_error("'" + robot + "' is not a robot name or a URDF file");
  }

  const std::vector<SearchPlace> places = SearchPlaces();
  for (const SearchPlace& place : places) {
    const fs::path candidate = place.dir / robot / kModelFile;
    if (IsRegularFile(candidate)) {
      return candidate;
    }
  }

  // Not found: say where we looked, what is there, and how to get the models.
  std::ostringstream message;
  message << "robot '" << robot << "' not found: no " << robot << "/" << kModelFile
          << " in any of these places, searched in order:\n";
  if (GetEnv("WBE_ROBOTS_PATH").empty()) {
    message << "  -  $WBE_ROBOTS_PATH: not set\n";
  }
  const bool conda_unset = GetEnv("CONDA_PREFIX").empty();
  bool conda_noted = false;
  const auto note_conda = [&] {
    if (conda_unset && !conda_noted) {
      message << "  -  $CONDA_PREFIX/" << kRobotsSubdir << ": CONDA_PREFIX not set\n";
      conda_noted = true;
    }
  };
  std::set<std::string> available;
  int number = 1;
  for (const SearchPlace& place : places) {
    if (place.origin == kSystemOrigin) {
      note_conda();
    }
    const bool exists = IsDirectory(place.dir);
    message << "  " << number++ << ". " << (place.dir / robot / kModelFile).string() << "  ["
            << place.origin << (exists ? "" : "; directory does not exist") << "]\n";
    if (exists) {
      for (std::string& name : RobotsIn(place.dir)) {
        available.insert(std::move(name));
      }
    }
  }
  note_conda();
  if (!available.empty()) {
    message << "Available robots:";
    for (const std::string& name : available) {
      message << " " << name;
    }
    message << "\n";
    for (const std::string& name : available) {
      if (Lowercase(name) == Lowercase(robot)) {
        message << "Did you mean '" << name << "'? Robot names are case-sensitive.\n";
        break;
      }
    }
  }
  AppendInstallHelp(message);
  throw std::runtime_error(message.str());
}

}  // namespace wbe::resolver
