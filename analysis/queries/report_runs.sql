-- Every run with what the report cites beside each figure: scenario, overrides, seed, git
-- revision, policies and trace level (the report's provenance lines and run table).
-- sqlite3 -header -column DB < analysis/queries/report_runs.sql
SELECT run_id, kind, status, scenario_path, overrides, seed, git_revision, spectrum_policy,
       search_policy, episodes, trace_level, batch, label, jammers
FROM run_list
ORDER BY run_id;
