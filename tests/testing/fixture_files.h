// Writers for the small real files tests read back: 16-bit PNG depth, JPG/PNG colour,
// instance PNGs and text files (through OpenCV, independent of the code under test's writers).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "metrics/base/image.h"

namespace rio10::testing {

void WriteTextFile(const std::filesystem::path& path, std::string_view contents);
// The bytes of a file ("" when it cannot be read), through rio10::ReadFile.
std::string ReadTextFile(const std::filesystem::path& path);
void WriteDepthPngFixture(const std::filesystem::path& path, const DepthImage& depth_mm);
void WriteInstancePngFixture(const std::filesystem::path& path, const InstanceImage& ids);
// Format from the extension (.jpg or .png).
void WriteColorFixture(const std::filesystem::path& path, const ColorImage& color);
// Decodes a colour image with OpenCV (RGB order), for tests below the dataset layer.
ColorImage ReadColorFixture(const std::filesystem::path& path);

}  // namespace rio10::testing
