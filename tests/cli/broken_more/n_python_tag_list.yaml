name: tagged
populations: !!python/object/apply:os.system [echo hello]
