#pragma once
/// The scheduler: walks a Graph in dependency order against the cache, deciding each node
/// (explain.h), running stale ones on worker threads, committing their outputs and skipping
/// the dependents of failed nodes. Internal to src/core; Executor (executor.h) is the API.
#include "core/cache.h"
#include "core/executor.h"
#include "core/graph.h"
#include "core/status_printer.h"

namespace relight::core {

/// Runs every stale node of `graph` (or options.only_node and the lookups upstream of it),
/// printing progress on `printer`; returns every node's result. Throws UserError when a
/// --node run reads an upstream node that is not in the cache.
RunSummary run_graph(const Graph& graph, NodeRunner& runner, const ExecutorOptions& options,
                     Cache& cache, StatusPrinter& printer);

/// What run_graph would do, without running or writing anything.
RunSummary plan_graph(const Graph& graph, const ExecutorOptions& options, Cache& cache);

}  // namespace relight::core
