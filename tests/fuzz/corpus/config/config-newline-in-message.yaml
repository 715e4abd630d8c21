model: {tension: "a\nb"}
