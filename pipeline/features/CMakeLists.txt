# Filled by its module's issue.
