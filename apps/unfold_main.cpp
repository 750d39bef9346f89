// unfold: detail-preserving canonical poses of articulated shapes. Thin front end over the
// library: each command is in apps/commands/, shared conventions in cli_common.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "index_settings.hpp"
#include "unfold/common/error.hpp"
#include "unfold/solve/process_settings.hpp"

int main(int argc, char** argv) {
  using namespace unfold::cli;
  unfold::solve::configure_process_for_solving();
  CLI::App app{"unfold: detail-preserving mesh unfolding for non-rigid shape retrieval", "unfold"};
  app.require_subcommand(1);
  app.fallthrough();
  auto& g = global_options();
  auto* quiet = app.add_flag("-q,--quiet", g.quiet, "no progress or warnings on stderr");
  auto* verbose = app.add_flag("-v,--verbose", g.verbose, "more detail on stderr (solver iterations)");
  quiet->excludes(verbose);  // which would win is a guess either way
  app.add_option("--threads", g.threads, "worker threads (0 = all cores)")->check(non_negative());
  app.set_version_flag("--version", version_text(), "print the version, the solver revision and the descriptor version");
  add_pose_command(app);
  add_tetrahedralize_command(app);
  add_example_command(app);
  add_evaluate_command(app);
  add_render_command(app);
  add_correspond_command(app);
  add_check_command(app);
  add_index_command(app);
  add_simplify_command(app);
  add_query_command(app);
  add_benchmark_command(app);
  add_list_command(app);
  add_export_command(app);
  // The global options work before or after the command; a command's --help lists only its own.
  for (CLI::App* command : app.get_subcommands({}))
    command->footer("Global options (before or after the command): -q/--quiet, -v/--verbose, --threads N; "
                    "`unfold --help` lists the commands.");
  // An empty option value (`--report ""` from an unset shell variable) is an error: for an
  // optional output it read as "not given", and the report was silently not written.
  for (CLI::App* command : app.get_subcommands({}))
    for (CLI::Option* option : command->get_options())
      if (!option->get_positional() && option->get_items_expected_max() > 0)
        option->check(CLI::Validator([](std::string& value) { return value.empty() ? std::string("the value is empty") : std::string(); },
                                     "", "non-empty"));
  // The first word that is not a global option names the command; CLI11 would only say "A
  // subcommand is required" for a misspelt one.
  int command_index = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--threads") {
      ++i;
      continue;
    }
    if (word.empty() || word[0] == '-') continue;
    try {
      app.get_subcommand(word);
    } catch (const CLI::OptionNotFound&) {
      print_error("unknown command '" + word + "' (`unfold --help` lists the commands)");
      return 2;
    }
    command_index = i;
    break;
  }
  // --help wins over everything else on the line: CLI11 validates the other options first, so
  // `unfold pose --help --alpha 0` printed an --alpha error instead of the help.
  std::vector<char*> help_argv;
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "-h" || std::string(argv[i]) == "--help") {
      help_argv = {argv[0]};
      if (command_index > 0) help_argv.push_back(argv[command_index]);
      help_argv.push_back(argv[i]);
      break;
    }
  try {
    if (help_argv.empty()) app.parse(argc, argv);
    else app.parse(static_cast<int>(help_argv.size()), help_argv.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    std::printf("%s\n", e.what());
    return 0;
  } catch (const CLI::RuntimeError& e) {  // a command's own exit code, its messages already printed
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    print_error(e.what());
    return 2;
  } catch (const unfold::Error& e) {
    print_error(e.what());
    return 1;
  } catch (const std::bad_alloc&) {  // where no file context named it (with_file_context)
    print_error(kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    print_error(std::string("internal: ") + e.what());
    return 1;
  }
  try {
    flush_standard_output();
  } catch (const unfold::Error& e) {
    print_error(e.what());
    return 1;
  }
  return 0;
}
