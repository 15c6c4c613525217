"""Analysis of a sweep: regimes of single runs, merged tables, power-law fits, figures."""
