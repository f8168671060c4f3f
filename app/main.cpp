// `facet`: compress measured spectral BRDFs and render measured vs compressed side by side.
// A thin wrapper: every subcommand is in app/cmd_<name>.cpp; library errors (facet::Error)
// become one line on stderr and exit status 1, and so does running out of memory (the command
// and the memory available named, never "std::bad_alloc").
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "app/commands.h"
#include "brdf/util/error.h"
#include "brdf/util/memory.h"
#include "brdf/util/progress.h"

int main(int argc, char** argv) {
  CLI::App app{"facet — measured spectral BRDFs: compress, render, compare"};
  app.require_subcommand(1);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress bars");
  facet::app::add_measure_command(app);
  facet::app::add_info_command(app);
  facet::app::add_eval_command(app);
  facet::app::add_fit_command(app);
  facet::app::add_export_command(app);
  facet::app::add_pack_command(app);
  facet::app::add_render_command(app);
  facet::app::add_merge_command(app);
  facet::app::add_compare_command(app);
  facet::app::add_run_command(app);
  facet::app::add_batch_command(app);
  app.parse_complete_callback([&] { facet::set_progress_enabled(!quiet); });
  // An unknown command word: name it and the known ones (CLI11 alone would only say that a
  // subcommand is required).
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (!a.empty() && a[0] == '-') continue;
    std::string known;
    bool found = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      found = found || sub->get_name() == a;
      known += (known.empty() ? "" : ", ") + sub->get_name();
    }
    if (!found) {
      std::fprintf(stderr, "facet: error: unknown command '%s' (commands: %s; see facet --help)\n", a.c_str(), known.c_str());
      return 2;
    }
    break;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const facet::Error& e) {
    std::fprintf(stderr, "facet: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    // What a size check up front did not catch: say what was being done and what there is,
    // not the C++ exception's name.
    std::string doing = "facet";
    for (int i = 1; i < argc && doing.size() < 200; ++i) doing += std::string(" ") + argv[i];
    if (doing.size() > 200) doing = doing.substr(0, 200) + "...";
    const facet::MemoryBudget b = facet::memory_budget();
    std::fprintf(stderr,
                 "facet: error: out of memory in `%s` (%s available now: %s); try a smaller input, film or "
                 "preset, or a machine with more memory\n",
                 doing.c_str(), facet::format_bytes(b.bytes).c_str(), b.source.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "facet: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
