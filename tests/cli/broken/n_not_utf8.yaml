name: tiny
populations:
  a: {kind: retinotopic, fields: [ÿþ]}
