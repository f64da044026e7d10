#pragma once
// The `traverse` command: one executable, subcommands like git's.
#include <string>
#include <string_view>
#include <vector>

namespace traverse::cli {

using Args = std::vector<std::string>;

int reconstruct_main(const Args& args);
int simulate_main(const Args& args);
int serve_main(const Args& args);
int token_main(const Args& args);
int migrate_main(const Args& args);

// Exit codes: 0 done, 2 bad input or usage (one clear line on stderr), 1 anything else.
constexpr int kExitOk = 0, kExitFailure = 1, kExitBadInput = 2;

// Reads a whole file; throws std::runtime_error naming the file and the reason.
std::string read_file(const std::string& path);
// Writes atomically (temporary file + rename), or to stdout for "-".
void write_file(const std::string& path, std::string_view bytes);

// "-h" or "--help" among a command's arguments.
bool asks_for_help(const std::string& arg);
// Writes a command's help to stdout; the exit code that follows it.
int print_help(std::string_view help);

// "--name value" or "--name=value"; advances i past what it consumed.
bool take_option(const Args& args, std::size_t& i, const std::string& name, std::string& value);
double parse_number(const std::string& option, const std::string& text);

}  // namespace traverse::cli
