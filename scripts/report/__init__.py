"""The study report of scripts/report.py: runs.json and the run folders -> tables, figures, report.html.

Modules: study_runs (runs.json and each run folder's figures), tables (Markdown, CSV, LaTeX
writers), study_tables (Tables 6.1, 6.2 and the run times), map_frame (map points into the
ground truth's frame), figures (the PNGs of one run), html_page (report.html).
"""
