# The plug-in SDK and host (issue: plug-in SDK) will live here.
