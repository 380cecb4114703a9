#pragma once
// Shared pieces of the subcommands: the session flags every procedure takes, duration parsing, and
// the mapping of failures to exit codes (0 ok, 1 out of limits, 2 bad input, 3 device/IO failure).

#include <functional>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/cli_app.hpp"
#include "core/record/record.hpp"
#include "core/time/duration.hpp"
#include "session/session.hpp"

namespace timerig::cli {

/// Adds --bench, --out, --seed, --conditions to a procedure subcommand.
void add_session_options(CLI::App& sub, SessionOptions& options, bool bench_required = true);

/// Opens the session a procedure runs in, with the global -v/--quiet applied.
std::unique_ptr<Session> open_session(SessionOptions options);

/// "600s", "10m", "250ms", "1.5h", or a bare number of seconds.
Duration parse_duration(const std::string& text, const std::string& flag);

/// Writes a finished record into the session's --out folder with its HTML report and CSV beside it,
/// prints where they went unless --quiet, and returns the record's path.
std::string write_outputs(const record::Record& record, const Session& session);

/// Writes a record and its HTML report (with the CSV of its plots) into `out_dir`; prints where
/// they went unless `quiet`. Returns the record's path. For commands that run without a Session.
std::string write_record_files(const record::Record& record, const std::string& out_dir, bool quiet);

/// Writes a record that was written before, with what was added to it since, over its file (and
/// its report), saying nothing.
void rewrite_record_files(const record::Record& record, const std::string& record_path);

/// The exit code a finished record calls for.
int exit_code_for(const record::Record& r);

}  // namespace timerig::cli
