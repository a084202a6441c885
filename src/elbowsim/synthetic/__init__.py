"""The demo cohort's simulator (synthetic Shimmer exports with known truth)."""
