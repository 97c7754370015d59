// Output files checked up front and written all or none; frame-numbered output names.
#include "tools/outputs.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include <unistd.h>

#include "core/error.h"
#include "core/log.h"
#include "io/image_io.h"

namespace voxel::tools {
namespace fs = std::filesystem;

namespace {

// The file an output name refers to, so that "o/x.png", "./o/x.png" and a link to it compare equal.
fs::path resolved(const fs::path& path)
{
    std::error_code ec;
    fs::path absolute = fs::absolute(path, ec);
    if (ec) absolute = path;
    fs::path canonical = fs::weakly_canonical(absolute, ec);
    return ec ? absolute.lexically_normal() : canonical;
}

std::string lowercase(std::string text)
{
    std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return text;
}

// The frame number's place in a pattern: where the conversion starts, its length, width and
// padding. Throws for any other '%' sequence and for a second conversion.
struct Conversion {
    size_t at = 0, length = 0;
    int width = 0;
    bool zeroPadded = false;
    bool found = false;
};

Conversion findConversion(const std::string& flag, const std::string& pattern)
{
    Conversion conversion;
    const std::string bad = concat(flag, " ", pattern, ": '%' must begin a frame number (%d, %4d, %04d) or be written %%");
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        size_t j = i + 1;
        const bool zero = j < pattern.size() && pattern[j] == '0';
        if (zero) ++j;
        int width = 0;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100) width = width * 10 + (pattern[j++] - '0');
        require(j < pattern.size() && pattern[j] == 'd' && width <= 20, bad);
        require(!conversion.found, concat(flag, " ", pattern, ": more than one frame number"));
        conversion = {i, j + 1 - i, width, zero, true};
        i = j;
    }
    return conversion;
}

} // namespace

OutputFiles::~OutputFiles()
{
    for (const Output& output : outputs_) {
        std::error_code ignored;
        if (!output.temporary.empty()) fs::remove(output.temporary, ignored);
    }
}

void OutputFiles::addInput(const fs::path& path) { inputs_.push_back(resolved(path)); }

void OutputFiles::add(const std::string& flag, const fs::path& path, const std::string& extension)
{
    const std::string name = concat(flag, " ", path.string());
    require(!path.filename().empty() && path.filename() != "." && path.filename() != "..", concat(name, ": not a file name"));
    require(lowercase(path.extension().string()) == extension, concat(name, ": the file name must end in ", extension));
    const fs::path file = resolved(path);
    std::error_code ec;
    require(!fs::is_directory(file, ec), concat(name, ": is a folder"));
    const fs::path folder = file.parent_path();
    require(fs::is_directory(folder, ec), concat(name, ": no such folder ", folder.string()));
    require(::access(folder.c_str(), W_OK | X_OK) == 0, concat(name, ": the folder ", folder.string(), " is not writable"));
    for (const fs::path& input : inputs_) require(file != input, concat(name, ": is an input of the command"));
    if (auto other = byResolved_.find(file); other != byResolved_.end()) {
        const Output& first = outputs_[other->second];
        throw Error(concat(name, ": the same file as ", first.flag, " ", first.path.string()));
    }
    byResolved_.emplace(file, outputs_.size());
    byPath_.emplace(path, outputs_.size());
    outputs_.push_back({flag, path, file, {}});
}

OutputFiles::Output& OutputFiles::find(const fs::path& path)
{
    if (auto found = byPath_.find(path); found != byPath_.end()) return outputs_[found->second];
    throw Error(concat(path.string(), ": not an output of this command"));
}

void OutputFiles::stage(const fs::path& path, const std::string& bytes)
{
    Output& output = find(path);
    require(output.temporary.empty(), concat(path.string(), ": written twice"));
    output.temporary = writeTemporaryFile(output.path, bytes);
}

void OutputFiles::commit()
{
    for (const Output& output : outputs_) require(!output.temporary.empty(), concat(output.path.string(), ": never written"));
    for (Output& output : outputs_) {
        const fs::path temporary = output.temporary;
        output.temporary.clear(); // renamed, or removed by the rename's failure
        renameTemporaryFile(temporary, output.path);
    }
}

bool frameNumbered(const std::string& flag, const std::string& pattern) { return findConversion(flag, pattern).found; }

std::string formatFrame(const std::string& pattern, int frame)
{
    const Conversion conversion = findConversion("pattern", pattern);
    std::string out;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (conversion.found && i == conversion.at) {
            char number[32];
            std::snprintf(number, sizeof number, conversion.zeroPadded ? "%0*d" : "%*d", conversion.width, frame);
            out += number;
            i += conversion.length - 1;
        } else {
            out += pattern[i];
            if (pattern[i] == '%') ++i; // "%%"
        }
    }
    return out;
}

} // namespace voxel::tools
