{ print "ok" > "/dev/null" } END { print "lines=" NR }
