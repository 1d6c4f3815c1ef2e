"""What a run returns: results, their records, summaries and status."""
