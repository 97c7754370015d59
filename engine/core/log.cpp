// Logging implementation: one global level and sink, guarded by a mutex so jobs may log.
#include "core/log.h"

#include <cstdio>
#include <mutex>

namespace voxel {
namespace {
std::mutex logMutex;
LogLevel currentLevel = LogLevel::Warning;
LogSink currentSink;

const char* levelName(LogLevel level)
{
    switch (level) {
    case LogLevel::Debug: return "debug";
    case LogLevel::Info: return "info";
    case LogLevel::Warning: return "warning";
    case LogLevel::Error: return "error";
    }
    return "?";
}
} // namespace

void setLogLevel(LogLevel level) { currentLevel = level; }
LogLevel logLevel() { return currentLevel; }

void logMessage(LogLevel level, const std::string& message)
{
    std::lock_guard lock(logMutex);
    if (currentSink) {
        currentSink(level, message);
        return;
    }
    std::fprintf(stderr, "[%s] %s\n", levelName(level), message.c_str());
}

LogSink setLogSink(LogSink sink)
{
    std::lock_guard lock(logMutex);
    LogSink previous = std::move(currentSink);
    currentSink = std::move(sink);
    return previous;
}

} // namespace voxel
