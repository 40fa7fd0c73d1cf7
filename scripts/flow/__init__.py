"""The HLS flow after the C++ front end: the pipeline schema (schema.py), vector sets
(vectors.py), the per-unit tools (units.py), the whole-pipeline top level (top.py) and the
reports (report.py). scripts/xls_flow.py runs them in order."""
