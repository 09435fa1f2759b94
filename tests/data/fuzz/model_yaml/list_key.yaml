name: list_key
? [a, b]
: 1
bodies: {}
joints: {}
