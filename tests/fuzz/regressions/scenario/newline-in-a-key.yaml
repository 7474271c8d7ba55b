"dt\nduration": 1
