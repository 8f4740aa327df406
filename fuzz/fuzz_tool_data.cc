// An existing ABB tooldata (`tcpcal tooldata --abb-tooldata`, tcpcal.tool_data's
// abb_tooldata), whose tframe FormatToolData replaces with the calibrated one.
#include "fuzz_input.h"
#include "tcpcal/controller/tool_data.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  tcpcal::ToolDataOptions options;
  options.abb_existing_tooldata = std::string(tcpcal::fuzz::Text(data, size));
  const tcpcal::Rigid3 flange_from_tool(Eigen::Quaterniond::Identity(),
                                        Eigen::Vector3d(1.0, -2.0, 165.0));
  tcpcal::fuzz::ExpectOnlyInputErrors(
      [&] { (void)tcpcal::FormatToolData(flange_from_tool, options); });
  return 0;
}
