"""Reading robot files and writing results."""
