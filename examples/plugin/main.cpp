// fill_node DAMAGED.csv OUT.csv [ban|spline|linear] [MODEL.pt]: the node with a real filler.
#include <ban/error.hpp>
#include <ban/fill/interpolate.hpp>
#include <ban/io/csv.hpp>
#include <ban/recover.hpp>

#include <cstdio>
#include <cstring>

#include "gap_fill_node.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fill_node DAMAGED.csv OUT.csv [ban|spline|linear] [MODEL.pt]\n");
    return 2;
  }
  try {
    const std::string method = argc > 3 ? argv[3] : "ban";
    std::shared_ptr<const ban::GapFiller> filler;
    if (method == "spline")
      filler = std::make_shared<ban::SplineFiller>();
    else if (method == "linear")
      filler = std::make_shared<ban::LinearFiller>();
    else {
      ban::RecoverOptions options;
      if (argc > 4) options.model_path = argv[4];
      filler = std::make_shared<ban::Recoverer>(options);
    }
    ban::Motion clip = ban::io::read_csv(argv[1]);
    const plugin::FillReport report = plugin::GapFillNode(filler).process(clip);
    ban::io::write_csv(clip, argv[2]);
    std::printf("%s\n", plugin::describe(report).c_str());
  } catch (const ban::Error& e) {
    std::fprintf(stderr, "fill_node: %s\n", e.what());
    return 1;
  }
  return 0;
}
