// sequence.yml, kinect<k>.yml and vicon.yml through the YAML reader (yaml-cpp).
#include <cstdint>
#include <string>

#include "mkpose/io/sequence.h"
#include "mkpose/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mkpose::SequenceInfo info;
  try {
    mkpose::ParseSequenceInfoText(text, "sequence.yml");
  } catch (const mkpose::InputError&) {
  }
  try {
    mkpose::ParseKinectCalibrationText(text, "kinect0.yml", info);
  } catch (const mkpose::InputError&) {
  }
  try {
    mkpose::ParseViconCalibrationText(text, "vicon.yml");
  } catch (const mkpose::InputError&) {
  }
  return 0;
}
