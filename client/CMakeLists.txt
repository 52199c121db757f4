# The thin command-line client (issue 5).
