"""Reading Shimmer exports and the cohort's sheets; writing tables."""
