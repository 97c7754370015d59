// Minimal leveled logging to stderr. Kept dependency-free so the portable benchmark binary needs
// nothing beyond the Vulkan loader; a sink hook lets tests capture messages (e.g. validation output).
#pragma once
#include <functional>
#include <sstream>
#include <string>

namespace voxel {

enum class LogLevel { Debug, Info, Warning, Error };

void setLogLevel(LogLevel level);
LogLevel logLevel();
void logMessage(LogLevel level, const std::string& message);

// Replaces where messages go (nullptr restores stderr). Returns the previous sink.
using LogSink = std::function<void(LogLevel, const std::string&)>;
LogSink setLogSink(LogSink sink);

template <typename... Args>
std::string concat(const Args&... args)
{
    std::ostringstream out;
    (out << ... << args);
    return out.str();
}

template <typename... Args> void logDebug(const Args&... args) { if (logLevel() <= LogLevel::Debug) logMessage(LogLevel::Debug, concat(args...)); }
template <typename... Args> void logInfo(const Args&... args) { if (logLevel() <= LogLevel::Info) logMessage(LogLevel::Info, concat(args...)); }
template <typename... Args> void logWarning(const Args&... args) { logMessage(LogLevel::Warning, concat(args...)); }
template <typename... Args> void logError(const Args&... args) { logMessage(LogLevel::Error, concat(args...)); }

} // namespace voxel
