#include <iostream>

#include "commands.h"
#include "exit_codes.h"
#include "input.h"
#include "nlohmann/json.hpp"

namespace primesh::cli {

void RegisterInfo(CLI::App& app, RunFunction& run) {
  auto input = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("info", "Print what a point-cloud file holds, as JSON");
  sub->add_option("INPUT", *input, "Point cloud (PLY, PCD, LAS, XYZ, PTS, CSV)")->required();
  sub->callback([&run, input] {
    run = [input] {
      std::optional<io::ReadResult> scan = ReadInput(*input);
      if (!scan) return kExitBadInput;
      nlohmann::ordered_json info = {{"format", io::FormatName(scan->format)},
                                     {"encoding", scan->encoding},
                                     {"points", scan->cloud.size()},
                                     {"dropped", scan->dropped},
                                     {"attributes", scan->attributes}};
      if (scan->cloud.empty()) {
        info["bbox"] = nullptr;
      } else {
        const Eigen::AlignedBox3f box = scan->cloud.BoundingBox();
        info["bbox"] = {{box.min().x(), box.min().y(), box.min().z()},
                        {box.max().x(), box.max().y(), box.max().z()}};
      }
      std::cout << info.dump() << "\n";
      return kExitDone;
    };
  });
}

}  // namespace primesh::cli
