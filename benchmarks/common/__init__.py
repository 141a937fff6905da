"""What every experiment shares: statistics, the verdict rule, Markdown tables, the command line."""
