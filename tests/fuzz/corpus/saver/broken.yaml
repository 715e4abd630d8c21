model: [
