# The job service (issue 5). Depends on engine/, never the other way.
