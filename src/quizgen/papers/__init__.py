"""Paper specs, assembly into lettered sets, and the build that writes PDFs, HTML and keys."""
