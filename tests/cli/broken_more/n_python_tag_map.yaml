name: tagged
populations:
  image: !!python/object:collections.OrderedDict {kind: retinotopic}
